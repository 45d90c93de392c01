# A heated PCB chessboard (copper squares warmer than the substrate) moved by hand in front of the static rig
# at 2 to 5 m, tilted up to +-60 deg, with pauses, in a lab room: a thermal-camera/LiDAR calibration recording.
name: calibration-board
description: Heated PCB chessboard 1.0 x 0.8 m, 9x7 inner corners, 80 mm squares, moved by hand in a lab
duration_s: 60
sky: {zenith_c: -20, horizon_c: 0}
ambient_c: 21
materials:
  wall:      {temp_c: 21.0, texture_k: 0.3, texture_scale_m: 1.0, gradient_k_per_m: [0, 0, 0.3], emissivity: 0.93, reflectivity: 60}
  floor:     {temp_c: 20.0, texture_k: 0.3, texture_scale_m: 0.5, emissivity: 0.95, reflectivity: 30}
  ceiling:   {temp_c: 22.0, texture_k: 0.2, texture_scale_m: 1.5, emissivity: 0.93, reflectivity: 70}
  substrate: {temp_c: 29.0, texture_k: 0.15, texture_scale_m: 0.3, gradient_k_per_m: [0.8, 0.6, 0], gradient_origin: [0.32, 0.24, 0], drift_k_per_min: -0.2, emissivity: 0.9, reflectivity: 70}
  copper:    {temp_c: 34.0, texture_k: 0.1, texture_scale_m: 0.3, gradient_k_per_m: [1.0, 0.8, 0], gradient_origin: [0.32, 0.24, 0], drift_k_per_min: -0.3, emissivity: 0.95, reflectivity: 140}
  desk:      {temp_c: 20.5, emissivity: 0.9, reflectivity: 50}
geometry:
  - {type: room, min: [-2, -5, 0], max: [9, 5, 3.2], wall: wall, floor: floor, ceiling: ceiling}
  - {type: box, center: [7.5, 3.0, 0.4], size: [1.6, 0.8, 0.8], material: desk}
  - {type: box, center: [8.6, -2.5, 1.0], size: [0.6, 1.2, 2.0], material: desk}
  - type: calibration_board
    inner_corners: [9, 7]
    square_m: 0.08
    size_m: [1.0, 0.8]
    thickness_m: 0.004
    substrate: substrate
    copper: copper
    move_s: 1.4
    pause_s: 1.1
    distance_m: [2.0, 5.0]
    max_tilt_deg: 60
random_blobs:
  - {count: 12, min: [8.9, -5, 0.3], max: [9, 5, 3.0], radius_m: [0.2, 0.6], delta_k: [-0.5, 0.8], material: wall}
trajectory:
  style: static
  static_pose: {xyz_m: [0, 0, 1.3], rpy_deg: [0, 0, 0]}
lidar: {rate_hz: 10}
