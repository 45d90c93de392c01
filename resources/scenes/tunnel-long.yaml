# The long-range drift test: 1.2 km of uniform circular road tunnel (9.5 m bore over a flat deck), driven one
# way for 1 km at 30-60 km/h, not loop-closable. The bore is the same everywhere along its axis except at the
# emergency niches (every 150 m, right wall) and cross-passages (every 250 m, left wall), so a LiDAR's
# point-to-plane alignment has nothing along the axis between them; the lamps (every 25 m) are flush with the
# lining. What a thermal camera can track on is the lining's temperature field: ring joints every 1.5 m and
# staggered segment joints (segmental lining), a slow gradient from the portal inwards, warm and cold patches,
# moisture seeping along some joints. `lining: smooth` is a shotcrete lining without joints (docs/simulator.md).
name: tunnel-long
description: Long circular road tunnel, 1 km of uniform segmental (or smooth) lining, vehicle 30-60 km/h, one way
duration_s: 80
sky: {zenith_c: -10, horizon_c: 2}
ambient_c: 12
materials:
  # Precast concrete lining: 11 C at the portal end warming 0.004 K/m inwards, crown warmer (warm air rises).
  lining:  {temp_c: 11.0, texture_k: 0.35, texture_scale_m: 0.6, gradient_k_per_m: [0.004, 0, 0.08], drift_k_per_min: 0.02, emissivity: 0.94, reflectivity: 40}
  asphalt: {temp_c: 12.5, texture_k: 0.5, texture_scale_m: 0.9, gradient_k_per_m: [0.003, 0, 0], emissivity: 0.95, reflectivity: 12}
  lamp:    {temp_c: 38.0, emissivity: 0.9, reflectivity: 150}
  niche:   {temp_c: 16.0, texture_k: 0.3, texture_scale_m: 0.4, emissivity: 0.9, reflectivity: 90}   # emergency phone and extinguisher cabinet
  door:    {temp_c: 14.0, emissivity: 0.85, reflectivity: 110}   # cross-passage door, warmer air of the other bore behind
  face:    {temp_c: 12.0, texture_k: 0.5, texture_scale_m: 1.0, emissivity: 0.95, reflectivity: 35}
geometry:
  - type: lined_tunnel
    lining: segmental          # segmental | smooth
    radius_m: 4.75
    centre_height_m: 1.6
    length_m: 1200
    facets: 48
    wall: lining
    deck: asphalt
    end: face
    ring_width_m: 1.5
    ring_joint_delta_k: -0.5
    segments_per_ring: 7
    segment_joint_delta_k: -0.3
    leak_fraction: 0.08
    leak_delta_k: -1.2
    lamps_every_m: 25
    lamp: lamp
    lamp_delta_k: 3.0
    niches_every_m: 150
    niche: niche
    passages_every_m: 250
    door: door
    lane_marking_delta_k: -0.6
    patches:
      - {count: 500, radius_m: [0.3, 1.2], delta_k: [-1.0, -0.2]}   # damp, cold
      - {count: 250, radius_m: [0.3, 1.0], delta_k: [0.2, 1.2]}     # warm: services behind the lining, exhaust soot
trajectory:
  style: vehicle
  # Right-hand lane, 2.0 m above the deck (a van's roof rack), from 100 m in to 100 m before the far end (the end
  # walls stay beyond the VLP-16's 100 m).
  waypoints: [[100, -1.8, 2.0], [1100, -1.8, 2.0]]
  speed_min_mps: 8.33
  speed_max_mps: 16.67
lidar: {rate_hz: 10}
