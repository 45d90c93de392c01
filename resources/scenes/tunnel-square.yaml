# Square tunnel (culvert / utility tunnel), 2.5 m, 80 m, colder ceiling, walked hand-held.
name: tunnel-square
description: Square tunnel 2.5 x 2.5 m, 80 m, colder ceiling, hand-held walk
duration_s: 60
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 9
materials:
  concrete: {temp_c: 10.5, texture_k: 0.6, texture_scale_m: 0.7, gradient_k_per_m: [0.008, 0, 0.1], drift_k_per_min: 0.03, emissivity: 0.95, reflectivity: 35}
  ceiling:  {temp_c: 7.0, texture_k: 0.5, texture_scale_m: 1.1, drift_k_per_min: -0.02, emissivity: 0.95, reflectivity: 35}
  floor:    {temp_c: 9.0, texture_k: 0.4, texture_scale_m: 0.3, emissivity: 0.96, reflectivity: 25}
  face:     {temp_c: 12.0, texture_k: 0.8, texture_scale_m: 0.5, emissivity: 0.95, reflectivity: 35}
  joint:    {temp_c: 9.8, emissivity: 0.95, reflectivity: 30}
  lamp:     {temp_c: 30.0, emissivity: 0.9, reflectivity: 120}
  pipe:     {temp_c: 45.0, texture_k: 0.2, texture_scale_m: 3.0, gradient_k_per_m: [-0.06, 0, 0], emissivity: 0.92, reflectivity: 60}
  cold_pipe: {temp_c: 6.0, emissivity: 0.9, reflectivity: 60}
  cabinet:  {temp_c: 14.0, emissivity: 0.85, reflectivity: 100}
geometry:
  - type: tunnel
    shape: square
    width_m: 2.5
    height_m: 2.5
    length_m: 80
    section_m: 0.5
    wall: concrete
    ceiling: ceiling
    floor: floor
    end: face
    ribs_every_m: 2.0          # segment joints
    rib_depth_m: 0.02
    rib_width_m: 0.05
    rib: joint
    lamps_every_m: 8
    lamp: lamp
    lamp_delta_k: 2.0
    niches_every_m: 20
    niche: cabinet
    pipes:
      - {y_m: -1.08, z_m: 2.1, radius_m: 0.08, material: pipe, wall_delta_k: 3.0}
      - {y_m: -1.10, z_m: 1.7, radius_m: 0.05, material: cold_pipe, wall_delta_k: -0.8}
    cables:
      - {y_m: 1.25, z_m: 1.8, radius_m: 0.015, delta_k: 2.0, sag_m: 0.05, span_m: 3.0}
random_blobs:
  - {count: 70, min: [0, -1.3, 0.1], max: [80, 1.3, 2.5], radius_m: [0.15, 0.7], delta_k: [-1.2, -0.3], material: concrete}
  - {count: 20, min: [0, -1.3, 2.4], max: [80, 1.3, 2.6], radius_m: [0.3, 0.8], delta_k: [-1.0, -0.3], material: ceiling}
trajectory:
  style: handheld
  waypoints: [[1.5, 0.0, 1.5], [40, -0.05, 1.5], [78.5, 0.05, 1.5]]
  speed_mps: 1.28
  jitter_rot_deg: 0.8
lidar: {rate_hz: 10}
# Planted anomalies (anomalies_truth.yaml): hot cable joints by the cable, warm lamp housings on the flat
# ceiling, cold wet patches on the lining, 0.05 to 1.8 m2 at 0.8 to 10 K.
anomalies:
  - {id: S1, kind: cable_joint, shape: disc, center: [10.0, 1.25, 1.4], normal: [0, -1, 0], size_m: [0.3], delta_k: 9.0, material: concrete}
  - {id: S2, kind: warm_lamp, shape: rect, center: [17.0, 0.6, 2.5], normal: [0, 0, -1], axis_u: [1, 0, 0], size_m: [0.5, 0.3], delta_k: 10.0, material: ceiling}
  - {id: S3, kind: wet_patch, shape: rect, center: [25.0, -1.25, 0.9], normal: [0, 1, 0], axis_u: [1, 0, 0], size_m: [1.5, 1.2], delta_k: -2.0, material: concrete}
  - {id: S4, kind: wet_patch, shape: rect, center: [33.0, 1.25, 0.7], normal: [0, -1, 0], axis_u: [1, 0, 0], size_m: [0.35, 0.3], delta_k: -1.5, material: concrete}
  - {id: S5, kind: water_ingress, shape: rect, center: [41.0, -0.4, 2.5], normal: [0, 0, -1], axis_u: [1, 0, 0], size_m: [1.0, 0.6], delta_k: -3.0, material: ceiling}
  - {id: S6, kind: cable_joint, shape: disc, center: [49.0, 1.25, 1.4], normal: [0, -1, 0], size_m: [0.26], delta_k: 5.0, material: concrete}
  - {id: S7, kind: wet_patch, shape: rect, center: [57.0, -1.25, 0.8], normal: [0, 1, 0], axis_u: [1, 0, 0], size_m: [0.8, 0.5], delta_k: -0.8, material: concrete}
  - {id: S8, kind: heat_leak, shape: rect, center: [65.0, 1.25, 1.0], normal: [0, -1, 0], axis_u: [1, 0, 0], size_m: [0.5, 0.4], delta_k: 1.5, material: concrete}
