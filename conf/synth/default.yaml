# Synthetic training data (`garmentkit synthesize`), CPU-sized. The paper-scale set is `synth=paper`.
# Schema, ranges and meaning: garmentkit/config_schema.py (SynthConfig) and garmentkit/synth/.
num_samples: 2000          # samples in the data set (the paper uses 100,000)
samples_per_shard: 100     # each shard is a pure function of (garment, config, seed, shard index)
resolution: 128            # crop size of the stored 2D body input and masks, pixels
workers: 2                 # local processes; 0 or 1 runs in this process
batch_size: 16             # bodies per body-model forward pass
shards: all                # which shards this run makes: all, 3, 3-7 or 0-9,20-29 (spread over machines)
dir: ""                    # data set root; empty: <output_dir>/synth (one folder per garment and config hash)

shape:                     # anny phenotypes, each in [0, 1]; anny gender 0 is male, 1 female
  age_years: [18, 65]      # morphological age, uniform
  gender: [0.0, 1.0]
  uniform_fraction: 0.2    # share of bodies with uniform height/weight/muscle/proportions (extremes)
  height: [0.0, 1.0]       # clip range
  weight: [0.0, 0.85]      # clip range (above 0.85 the template garments are far too small)

pose:                      # degrees from the A-pose, triangular [min, mode, max]; left and right independent
  spine_flexion: [-10, 2, 25]     # + bends forward
  spine_side: [-12, 0, 12]
  spine_twist: [-25, 0, 25]
  neck_flexion: [-20, 5, 30]
  neck_side: [-15, 0, 15]
  neck_twist: [-45, 0, 45]
  clavicle_raise: [-5, 0, 15]
  shoulder_twist: [-40, 0, 40]
  arm_modes: [0.5, 0.35, 0.15]     # weights of down, out, raised (each arm draws its own)
  down:
    shoulder_raise: [-38, -30, -15]  # from the A-pose: -38 hangs at the side, 45 horizontal
    shoulder_forward: [-25, 5, 40]   # swing forward (+) or back (-)
    elbow_bend: [0, 10, 100]
  out:
    shoulder_raise: [-20, 10, 50]
    shoulder_forward: [-30, 10, 85]
    elbow_bend: [0, 30, 135]
  raised:
    shoulder_raise: [40, 75, 100]
    shoulder_forward: [-20, 10, 60]
    elbow_bend: [0, 30, 135]
  hip_side: [-4, 2, 20]            # + spreads the leg outwards
  hip_twist: [-15, 0, 20]
  leg_modes: [0.5, 0.35, 0.15]     # weights of standing, walking, crouching
  standing:
    lead_hip: [-8, 0, 12]          # + swings the thigh forward
    trail_hip: [-8, 0, 12]
    lead_knee: [0, 3, 15]
    trail_knee: [0, 3, 15]
    spine_flexion: [0, 0, 0]       # added to the spine's own draw
  walking:
    lead_hip: [0, 20, 40]
    trail_hip: [-30, -12, 0]
    lead_knee: [0, 10, 40]
    trail_knee: [0, 25, 70]
    spine_flexion: [0, 2, 8]
  crouching:
    lead_hip: [40, 80, 105]
    trail_hip: [30, 70, 100]
    lead_knee: [50, 100, 130]
    trail_knee: [40, 90, 130]
    spine_flexion: [5, 20, 40]

camera:                    # weak perspective (garmentkit.camera); framing: detect.crop_padding
  yaw: [-180, 180]         # uniform: the full circle around the body
  pitch: [-20, 0, 20]      # triangular
  roll: [-10, 0, 10]
  scale_jitter: 0.06       # relative jitter of the crop size
  shift_jitter: 0.04       # jitter of the crop centre, normalised crop units

solver:                    # E = E_c + rigidity E_r + laplacian E_s (paper Sec. 3.5), plus collisions
  iterations: 3            # local/global iterations
  contact_weight: 50.0     # weight of the contact term E_c (per contact vertex)
  rigidity: 1.0            # lambda_r (ARAP)
  laplacian: 0.5           # lambda_s (rotated Laplacian coordinates)
  collision_weight: 2.0    # pull towards the collision-free projection of each vertex
  collision_margin_m: 0.004  # garment vertices are kept this far outside the body
  skirt_blend_m: 0.2       # from the hips down, over this depth a skirt's skinning moves onto the legs (front: leading leg)
