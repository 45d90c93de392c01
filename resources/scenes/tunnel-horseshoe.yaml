# Horseshoe tunnel, 2.5 m wide and high, 70 m long, walked forward hand-held (about 1.2 m/s) in the dark.
# Long and repetitive on purpose: steel arches every 1.5 m, lamps every 10 m, a hot pipe and cables.
name: tunnel-horseshoe
description: Horseshoe tunnel 2.5 x 2.5 m, 70 m, hand-held walk with gait sway and hand jitter
duration_s: 56
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 10
materials:
  shotcrete: {temp_c: 11.0, texture_k: 0.7, texture_scale_m: 0.6, gradient_k_per_m: [0.01, 0, 0.25], drift_k_per_min: 0.02, emissivity: 0.94, reflectivity: 30}
  crown:     {temp_c: 11.8, texture_k: 0.5, texture_scale_m: 0.9, drift_k_per_min: 0.02, emissivity: 0.94, reflectivity: 30}
  floor:     {temp_c: 9.5, texture_k: 0.5, texture_scale_m: 0.25, emissivity: 0.95, reflectivity: 20}
  face:      {temp_c: 12.5, texture_k: 1.0, texture_scale_m: 0.5, emissivity: 0.95, reflectivity: 35}
  arch:      {temp_c: 10.4, texture_k: 0.1, texture_scale_m: 1.0, emissivity: 0.7, reflectivity: 90}
  lamp:      {temp_c: 34.0, emissivity: 0.9, reflectivity: 120}
  pipe:      {temp_c: 38.0, texture_k: 0.3, texture_scale_m: 2.0, gradient_k_per_m: [-0.05, 0, 0], emissivity: 0.9, reflectivity: 60}
  cabinet:   {temp_c: 13.5, emissivity: 0.85, reflectivity: 100}
geometry:
  - type: tunnel
    shape: horseshoe
    width_m: 2.5
    height_m: 2.5
    length_m: 70
    section_m: 0.5
    wall: shotcrete
    ceiling: crown
    floor: floor
    end: face
    ribs_every_m: 1.5
    rib_depth_m: 0.06
    rib_width_m: 0.15
    rib: arch
    lamps_every_m: 10
    lamp: lamp
    lamp_delta_k: 3.0
    niches_every_m: 17
    niche: cabinet
    pipes:
      - {y_m: -1.05, z_m: 0.45, radius_m: 0.06, material: pipe, wall_delta_k: 2.0}
    cables:
      - {y_m: 1.25, z_m: 1.0, radius_m: 0.012, delta_k: 2.5, sag_m: 0.06, span_m: 2.5}
      - {y_m: 1.25, z_m: 0.85, radius_m: 0.010, delta_k: 1.5, sag_m: 0.04, span_m: 2.5}
random_blobs:
  - {count: 60, min: [0, -1.3, 0.2], max: [70, 1.3, 2.4], radius_m: [0.15, 0.6], delta_k: [-1.5, -0.4], material: shotcrete}  # wet patches
  - {count: 25, min: [0, -1.3, 0.2], max: [70, 1.3, 2.4], radius_m: [0.2, 0.5], delta_k: [0.3, 1.2], material: shotcrete}    # warm leaks
trajectory:
  style: handheld
  waypoints: [[1.5, 0.0, 1.5], [35, 0.05, 1.5], [68.5, -0.05, 1.5]]
  speed_mps: 1.2
  gait_sway_m: 0.02
  jitter_rot_deg: 0.8
lidar: {rate_hz: 10}
# Planted anomalies (anomalies_truth.yaml) on the straight lower walls and the floor: hot cable joints, a warm
# wall lamp, cold wet patches on the lining, 0.05 to 1 m2 at 0.8 to 10 K.
anomalies:
  - {id: T1, kind: cable_joint, shape: disc, center: [12.0, 1.25, 0.6], normal: [0, -1, 0], size_m: [0.3], delta_k: 8.0, material: shotcrete}
  - {id: T2, kind: wet_patch, shape: rect, center: [20.0, -1.25, 0.95], normal: [0, 1, 0], axis_u: [1, 0, 0], size_m: [1.4, 0.5], delta_k: -2.0, material: shotcrete}
  - {id: T3, kind: warm_lamp, shape: rect, center: [28.0, 1.25, 0.6], normal: [0, -1, 0], axis_u: [1, 0, 0], size_m: [0.4, 0.25], delta_k: 10.0, material: shotcrete}
  - {id: T4, kind: wet_patch, shape: rect, center: [35.0, -1.25, 0.95], normal: [0, 1, 0], axis_u: [1, 0, 0], size_m: [0.3, 0.35], delta_k: -1.5, material: shotcrete}
  - {id: T5, kind: wet_patch, shape: rect, center: [42.0, 0.5, 0.0], normal: [0, 0, 1], axis_u: [1, 0, 0], size_m: [1.0, 0.8], delta_k: -3.0, material: floor}
  - {id: T6, kind: heat_leak, shape: disc, center: [50.0, 1.25, 0.6], normal: [0, -1, 0], size_m: [0.5], delta_k: 3.0, material: shotcrete}
  - {id: T7, kind: wet_patch, shape: rect, center: [57.0, -1.25, 1.0], normal: [0, 1, 0], axis_u: [1, 0, 0], size_m: [0.6, 0.5], delta_k: -0.8, material: shotcrete}
  - {id: T8, kind: cable_joint, shape: disc, center: [63.0, 1.25, 0.6], normal: [0, -1, 0], size_m: [0.26], delta_k: 5.0, material: shotcrete}
