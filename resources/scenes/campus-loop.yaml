# Outdoor campus: a 640 m loop of roads (plus a cross street) with buildings, parked cars, trees, lamp posts
# and kerbs, driven at 5 to 8 m/s once round and on past the start (revisits). Day and night profiles.
name: campus-loop
description: Campus road loop 200 x 120 m (640 m), driven at 5-8 m/s, day or night
duration_s: 105
sky: {zenith_c: -40, horizon_c: -2}
ambient_c: 18
materials:
  asphalt:   {temp_c: 36.0, texture_k: 1.2, texture_scale_m: 1.5, drift_k_per_min: 0.3, emissivity: 0.95, reflectivity: 12}
  kerb:      {temp_c: 29.0, texture_k: 0.6, texture_scale_m: 0.5, emissivity: 0.94, reflectivity: 60}
  sidewalk:  {temp_c: 31.0, texture_k: 1.0, texture_scale_m: 0.8, drift_k_per_min: 0.2, emissivity: 0.94, reflectivity: 50}
  grass:     {temp_c: 24.0, texture_k: 2.0, texture_scale_m: 2.0, emissivity: 0.97, reflectivity: 35}
  brick:     {temp_c: 27.0, texture_k: 0.8, texture_scale_m: 1.2, gradient_k_per_m: [0, 0, -0.15], drift_k_per_min: 0.1, emissivity: 0.93, reflectivity: 45}
  concrete:  {temp_c: 25.0, texture_k: 0.7, texture_scale_m: 2.0, gradient_k_per_m: [0, 0, -0.1], emissivity: 0.94, reflectivity: 55}
  cladding:  {temp_c: 29.5, texture_k: 0.4, texture_scale_m: 3.0, emissivity: 0.8, reflectivity: 80}
  window:    {temp_c: 19.0, emissivity: 0.84, reflectivity: 10}
  roof:      {temp_c: 42.0, texture_k: 1.0, texture_scale_m: 3.0, emissivity: 0.92, reflectivity: 30}
  car_body:  {temp_c: 31.0, texture_k: 0.5, texture_scale_m: 0.8, emissivity: 0.85, reflectivity: 100}
  car_glass: {temp_c: 23.0, emissivity: 0.84, reflectivity: 15}
  tyre:      {temp_c: 30.0, emissivity: 0.95, reflectivity: 8}
  trunk:     {temp_c: 22.0, texture_k: 0.5, texture_scale_m: 0.3, emissivity: 0.96, reflectivity: 40}
  crown:     {temp_c: 20.5, texture_k: 1.5, texture_scale_m: 0.6, emissivity: 0.97, reflectivity: 45}
  lamp_post: {temp_c: 28.0, emissivity: 0.8, reflectivity: 90}
  lamp_head: {temp_c: 27.0, emissivity: 0.85, reflectivity: 90}
geometry:
  - type: campus
    roads: &roads
      - [[0, 0], [200, 0]]
      - [[200, 0], [200, 120]]
      - [[200, 120], [0, 120]]
      - [[0, 120], [0, 0]]
      - [[100, 0], [100, 120]]
    road_width_m: 10
    road: asphalt
    kerb: kerb
    sidewalk: sidewalk
    grass: grass
    facades: [brick, concrete, cladding]
    window: window
    roof: roof
    car_body: car_body
    car_glass: car_glass
    tyre: tyre
    trunk: trunk
    crown: crown
    lamp_post: lamp_post
    lamp_head: lamp_head
    buildings_per_100m: 3
    cars_per_100m: 5
    trees_per_100m: 6
    lamps_every_m: 30
    warm_window_fraction: 0.15
    hot_car_fraction: 0.3
random_blobs:
  - {count: 150, min: [-10, -10, 0], max: [210, 130, 0.05], radius_m: [0.5, 2.0], delta_k: [-3.0, -0.5], material: asphalt}  # wet patches, shade
  - {count: 60, min: [-10, -10, 0], max: [210, 130, 0.2], radius_m: [0.4, 1.0], delta_k: [1.0, 4.0], material: asphalt}     # manholes, patches
# Planted anomalies (anomalies_truth.yaml) on road-facing facades the drive sees within 45 m, in the order it
# meets them: thermal bridges at slab edges, missing insulation, warm window frames, damp patches, vents.
facade_anomalies: {count: 10, range_m: 45, min_separation_m: 15}
trajectory:
  style: vehicle
  # Right-hand traffic, driving anticlockwise round the block, 1.5 m right of the centre line (clear of the
  # cars parked along the kerbs).
  waypoints: [[60, -1.5, 1.65], [201.5, -1.5, 1.65], [201.5, 121.5, 1.65], [-1.5, 121.5, 1.65], [-1.5, -1.5, 1.65]]
  closed: true
  corner_radius_m: 7
  speed_min_mps: 5
  speed_max_mps: 8
lidar: {rate_hz: 10}
profiles:
  night:
    sky: {zenith_c: -28, horizon_c: -8}
    ambient_c: 2
    materials:
      asphalt:   {temp_c: 4.5, texture_k: 0.5, drift_k_per_min: -0.05}
      kerb:      {temp_c: 3.2, texture_k: 0.3}
      sidewalk:  {temp_c: 3.6, texture_k: 0.4, drift_k_per_min: -0.04}
      grass:     {temp_c: 0.6, texture_k: 0.6}
      brick:     {temp_c: 4.8, texture_k: 0.3, gradient_k_per_m: [0, 0, 0.03], drift_k_per_min: -0.02}
      concrete:  {temp_c: 4.2, texture_k: 0.3, gradient_k_per_m: [0, 0, 0.02]}
      cladding:  {temp_c: 2.5, texture_k: 0.2}
      window:    {temp_c: 4.8}
      roof:      {temp_c: 0.5, texture_k: 0.3}
      car_body:  {temp_c: 1.8, texture_k: 0.2}
      car_glass: {temp_c: 0.8}
      tyre:      {temp_c: 2.5}
      trunk:     {temp_c: 2.8, texture_k: 0.2}
      crown:     {temp_c: 1.5, texture_k: 0.5}
      lamp_post: {temp_c: 2.2}
      lamp_head: {temp_c: 28.0}
    random_blobs:
      - {count: 150, min: [-10, -10, 0], max: [210, 130, 0.05], radius_m: [0.5, 2.0], delta_k: [-0.8, -0.2], material: asphalt}
      - {count: 60, min: [-10, -10, 0], max: [210, 130, 0.2], radius_m: [0.4, 1.0], delta_k: [0.5, 2.0], material: asphalt}
