# Morning sun on the campus, compressed: every surface warms in proportion to how far above the 19 C windows it
# starts (dark sunlit asphalt and roofs fastest, vegetation and glass least), dT = 0.25 x (T0 - 19 C) by the
# revisit 96 s in (the paper's "30 minutes later": asphalt +4.3 K, roof +5.8 K, brick +2 K, grass +1.3 K,
# windows 0). Image-wide this is a gain change (a = 1.25 about 19 C), which an offset b alone cannot model.
materials:
  asphalt:   {drift_k_per_min: 2.66}
  roof:      {drift_k_per_min: 3.59}
  sidewalk:  {drift_k_per_min: 1.88}
  car_body:  {drift_k_per_min: 1.88}
  tyre:      {drift_k_per_min: 1.72}
  cladding:  {drift_k_per_min: 1.64}
  kerb:      {drift_k_per_min: 1.56}
  lamp_post: {drift_k_per_min: 1.41}
  brick:     {drift_k_per_min: 1.25}
  lamp_head: {drift_k_per_min: 1.25}
  concrete:  {drift_k_per_min: 0.94}
  grass:     {drift_k_per_min: 0.78}
  car_glass: {drift_k_per_min: 0.63}
  trunk:     {drift_k_per_min: 0.47}
  crown:     {drift_k_per_min: 0.23}
  window:    {drift_k_per_min: 0.0}
