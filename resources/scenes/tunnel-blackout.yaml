# Thermal blackouts in a 60 m square utility tunnel walked hand-held: a 12 m stretch of steam from a leaking
# pipe (the thermal image loses 70 % of its contrast, the LiDAR half its returns and sees spurious near returns
# in the cloud), a NUC storm (five shutter events in 4.3 s: frozen frames and offset jumps) and, at the end, a
# plain isothermal bulkhead the walker stops 0.5 m in front of (nothing for a thermal camera to track on,
# while the LiDAR still sees the tunnel round it).
name: tunnel-blackout
description: Square tunnel 60 m with a steam stretch, a NUC storm and a plain isothermal wall at close range, hand-held
duration_s: 52
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 14
materials:
  concrete: {temp_c: 14.5, texture_k: 0.6, texture_scale_m: 0.7, gradient_k_per_m: [0.01, 0, 0.1], drift_k_per_min: 0.03, emissivity: 0.95, reflectivity: 35}
  ceiling:  {temp_c: 12.0, texture_k: 0.5, texture_scale_m: 1.1, emissivity: 0.95, reflectivity: 35}
  floor:    {temp_c: 13.0, texture_k: 0.4, texture_scale_m: 0.3, emissivity: 0.96, reflectivity: 25}
  face:     {temp_c: 14.0, texture_k: 0.8, texture_scale_m: 0.5, emissivity: 0.95, reflectivity: 35}
  joint:    {temp_c: 13.6, emissivity: 0.95, reflectivity: 30}
  lamp:     {temp_c: 30.0, emissivity: 0.9, reflectivity: 120}
  pipe:     {temp_c: 40.0, texture_k: 0.2, texture_scale_m: 3.0, emissivity: 0.92, reflectivity: 60}
  plaster:  {temp_c: 15.0, emissivity: 0.94, reflectivity: 50}   # the bulkhead: one temperature, no texture
geometry:
  - type: tunnel
    shape: square
    width_m: 2.5
    height_m: 2.5
    length_m: 60
    section_m: 0.5
    wall: concrete
    ceiling: ceiling
    floor: floor
    end: face
    ribs_every_m: 2.0
    rib_depth_m: 0.02
    rib_width_m: 0.05
    rib: joint
    lamps_every_m: 8
    lamp: lamp
    lamp_delta_k: 2.0
    pipes:
      - {y_m: -1.08, z_m: 2.1, radius_m: 0.08, material: pipe, wall_delta_k: 3.0}
  - {type: box, center: [58.1, 0, 1.25], size: [0.2, 2.5, 2.5], material: plaster}
random_blobs:
  - {count: 50, min: [0, -1.3, 0.1], max: [57, 1.3, 2.5], radius_m: [0.15, 0.7], delta_k: [-1.2, -0.3], material: concrete}
# Steam from the hot pipe's leaking flange, filling the section from 14 to 26 m.
obscurants:
  - {kind: steam, min: [14, -1.3, -0.1], max: [26, 1.3, 2.6], temp_c: 32, contrast_loss: 0.7, return_loss: 0.5, spurious: 0.15, fade_m: 1.0}
camera:
  nuc_times_s: [30.0, 31.2, 32.0, 33.5, 34.3]   # a NUC storm (the camera re-calibrating after the steam)
  nuc_freeze_s: 0.5
trajectory:
  style: handheld
  waypoints: [[1.5, 0.0, 1.5], [30, -0.05, 1.5], [57.5, 0.0, 1.5]]
  speed_mps: 1.2
  jitter_rot_deg: 0.8
lidar: {rate_hz: 10}
