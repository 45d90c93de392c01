# Indoor corridor loop round a central block (doors, radiators under windows, hot and cold pipes, lamps),
# walked hand-held once round and back to the start, so a loop can close.
name: building-corridor
description: Indoor corridor loop 22 x 14 m, hand-held walk returning to the start
duration_s: 60
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 21
materials:
  plaster:   {temp_c: 21.0, texture_k: 0.35, texture_scale_m: 0.8, gradient_k_per_m: [0, 0, 0.4], drift_k_per_min: 0.02, emissivity: 0.93, reflectivity: 60}
  inner:     {temp_c: 20.4, texture_k: 0.3, texture_scale_m: 1.0, gradient_k_per_m: [0.02, 0.0, 0.35], emissivity: 0.93, reflectivity: 55}
  floor:     {temp_c: 19.5, texture_k: 0.4, texture_scale_m: 0.4, emissivity: 0.95, reflectivity: 30}
  ceiling:   {temp_c: 22.5, texture_k: 0.3, texture_scale_m: 1.5, emissivity: 0.93, reflectivity: 70}
  door:      {temp_c: 20.0, texture_k: 0.2, texture_scale_m: 0.3, emissivity: 0.9, reflectivity: 45}
  glass:     {temp_c: 9.0, gradient_k_per_m: [0, 0, 1.0], emissivity: 0.84, reflectivity: 8}
  radiator:  {temp_c: 46.0, gradient_k_per_m: [0, 0, 6.0], emissivity: 0.93, reflectivity: 70}
  lamp:      {temp_c: 33.0, emissivity: 0.9, reflectivity: 110}
  pipe_hot:  {temp_c: 52.0, texture_k: 0.5, texture_scale_m: 3.0, emissivity: 0.9, reflectivity: 60}
  pipe_cold: {temp_c: 13.0, emissivity: 0.9, reflectivity: 60}
geometry:
  - type: corridor_loop
    outer_size_m: [22, 14]
    corridor_width_m: 2.2
    height_m: 2.7
    wall: plaster
    inner_wall: inner
    floor: floor
    ceiling: ceiling
    door: door
    doors_every_m: 5
    window: glass
    radiator: radiator
    windows_every_m: 4.5
    lamp: lamp
    lamps_every_m: 3.5
    pipe: pipe_hot
    cold_pipe: pipe_cold
random_blobs:
  - {count: 40, min: [0, 0, 0.2], max: [22, 14, 2.6], radius_m: [0.2, 0.6], delta_k: [-0.8, 0.9], material: plaster}
  - {count: 25, min: [0, 0, 0.2], max: [22, 14, 2.6], radius_m: [0.2, 0.5], delta_k: [-0.6, 0.8], material: inner}
trajectory:
  style: handheld
  waypoints: [[8, 1.1, 1.55], [20.9, 1.1, 1.55], [20.9, 12.9, 1.55], [1.1, 12.9, 1.55], [1.1, 1.1, 1.55]]
  closed: true
  corner_radius_m: 0.8
  speed_mps: 1.1
  jitter_rot_deg: 0.7
lidar: {rate_hz: 10}
# Planted anomalies (anomalies_truth.yaml): a warm heating pipe behind the inner wall, a cold damp corner, and
# patches from 0.05 to 1 m2 at 0.8 to 6 K, on the walls the walk passes.
anomalies:
  - {id: C1, kind: radiator_pipe, shape: rect, center: [11.0, 2.2, 1.25], normal: [0, -1, 0], axis_u: [1, 0, 0], size_m: [0.15, 2.2], delta_k: 2.5, material: inner}
  - {id: C2, kind: damp_corner, shape: rect, center: [22.0, 0.4, 0.45], normal: [-1, 0, 0], axis_u: [0, 1, 0], size_m: [0.6, 0.6], delta_k: -2.5, material: plaster}
  - {id: C3, kind: heat_leak, shape: rect, center: [11.45, 0.0, 1.6], normal: [0, 1, 0], axis_u: [1, 0, 0], size_m: [0.5, 0.5], delta_k: 1.5, material: plaster}
  - {id: C4, kind: warm_spot, shape: disc, center: [15.5, 2.2, 1.2], normal: [0, -1, 0], size_m: [0.25], delta_k: 4.0, material: inner}
  - {id: C5, kind: cool_patch, shape: rect, center: [17.5, 2.2, 1.5], normal: [0, -1, 0], axis_u: [1, 0, 0], size_m: [0.8, 0.6], delta_k: -1.0, material: inner}
  - {id: C6, kind: heat_leak, shape: rect, center: [22.0, 1.6, 1.8], normal: [-1, 0, 0], axis_u: [0, 1, 0], size_m: [0.3, 0.35], delta_k: 3.0, material: plaster}
  - {id: C7, kind: warm_duct, shape: rect, center: [19.8, 5.0, 1.0], normal: [1, 0, 0], axis_u: [0, 1, 0], size_m: [1.0, 1.0], delta_k: 6.0, material: inner}
  - {id: C8, kind: thermal_bridge, shape: rect, center: [22.0, 7.0, 1.6], normal: [-1, 0, 0], axis_u: [0, 1, 0], size_m: [1.2, 0.15], delta_k: -3.0, material: plaster}
  - {id: C9, kind: damp_patch, shape: rect, center: [19.8, 9.5, 0.5], normal: [1, 0, 0], axis_u: [0, 1, 0], size_m: [0.4, 0.3], delta_k: -1.5, material: inner}
  - {id: C10, kind: heat_leak, shape: rect, center: [15.0, 14.0, 1.9], normal: [0, -1, 0], axis_u: [1, 0, 0], size_m: [1.4, 1.4], delta_k: 2.0, material: plaster}
