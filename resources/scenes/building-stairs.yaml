# Height changes carried by hand: a 1:12 ramp up 1 m, a landing, a flight of 12 stairs up 2.04 m (0.17 m rise,
# 0.28 m run) and the upper floor, in a 5 m wide hall. The walker pitches with the slope (looking up the ramp
# and the stairs), with gait bob and hand shake; the camera climbs 3.04 m in 30 m. Breaks trackers that assume
# a flat floor or a constant height (a planar motion prior, floor-plane constraints).
name: building-stairs
description: Hall with a 1:12 ramp, a landing and a flight of 12 stairs carried by hand, pitch following the slope
duration_s: 30
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 20
materials:
  plaster:  {temp_c: 20.5, texture_k: 0.5, texture_scale_m: 0.8, gradient_k_per_m: [0, 0, 0.25], emissivity: 0.93, reflectivity: 60}
  floor:    {temp_c: 19.5, texture_k: 0.5, texture_scale_m: 0.4, emissivity: 0.95, reflectivity: 30}
  ceiling:  {temp_c: 22.0, texture_k: 0.3, texture_scale_m: 1.2, emissivity: 0.93, reflectivity: 70}
  ramp:     {temp_c: 19.0, texture_k: 0.6, texture_scale_m: 0.3, emissivity: 0.95, reflectivity: 40}
  stone:    {temp_c: 18.5, texture_k: 0.4, texture_scale_m: 0.2, emissivity: 0.94, reflectivity: 45}
  radiator: {temp_c: 42.0, emissivity: 0.9, reflectivity: 80}
geometry:
  - {type: room, min: [-2, -2.5, 0], max: [32, 2.5, 7.5], wall: plaster, floor: floor, ceiling: ceiling}
  - type: quad
    corners: [[4, -1.2, 0.0], [16, -1.2, 1.0], [16, 1.2, 1.0], [4, 1.2, 0.0]]
    material: ramp
  - {type: box, center: [17.5, 0, 0.5], size: [3.0, 2.4, 1.0], material: floor}     # landing
  - {type: stairs, start: [19, 0, 1.0], steps: 12, rise_m: 0.17, run_m: 0.28, width_m: 2.4, material: stone}
  - {type: box, center: [27.18, 0, 1.52], size: [9.64, 5.0, 3.04], material: floor} # upper floor
  - {type: box, center: [10, 2.42, 0.5], size: [1.2, 0.12, 0.6], material: radiator}
  - {type: box, center: [26, -2.42, 3.6], size: [1.2, 0.12, 0.6], material: radiator}
blobs:
  - {center: [10, 2.5, 1.2], radius_m: 0.5, delta_k: 3.0, material: plaster}
  - {center: [26, -2.5, 4.3], radius_m: 0.5, delta_k: 3.0, material: plaster}
random_blobs:
  - {count: 60, min: [-2, -2.5, 0.2], max: [32, 2.5, 7.3], radius_m: [0.2, 0.6], delta_k: [-0.8, 0.8], material: plaster}
trajectory:
  style: handheld
  waypoints: [[0.5, 0, 1.6], [4, 0, 1.6], [16, 0, 2.6], [19, 0, 2.6], [22.36, 0, 4.64], [28, 0, 4.64]]
  corner_radius_m: 0.6
  speed_mps: 1.0
  jitter_rot_deg: 0.8
  pitch_follows_slope: 0.6
lidar: {rate_hz: 10}
