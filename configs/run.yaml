# Options of `agronav run`. Every key is optional; the values here are the
# defaults. Pass with: agronav run --config configs/run.yaml (a flag given on
# the command line overrides its key; a flag not given never does).
method: fused              # fused (one network: segmentation and lines; `model`) | classical (excess green; line_model or crop-row voting) | learned (seg_model, then lines on its overlay)
model: ""                  # fused: a model from `agronav train fused`; "" = models/nav-fused-mobilenetv3-small-os16-hough-context.agronav (or $AGRONAV_MODEL)
line_kind: ""              # fused: row | boundary lines bound the lane; "" = what the model recommends (its card), the other kind where that gives no lane
overlay_input: false       # frames are ready overlays: only lines (line_model, else crop rows) and the lane
analysis_width: 640        # wider frames are analysed at this width
seg_model: ""              # learned: a model file from `agronav train seg`
seg_input_width: 640       # learned: the width the network sees
line_model: ""             # learned, classical: a Deep Hough model from `agronav train lines` (else crop-row voting)
line_threshold: 0.1        # Hough-map probability threshold of a line model (Agronav: 0.1)
fused_threshold: 0.2       # fused: the same for its maps (chosen on CRDLD train and synthetic tuning fields: docs/results.md)
fused_fallback_threshold: 0.1   # fused: where neither kind gives a lane at fused_threshold, the maps are read again at this (0: never)
mask_refinement:           # fused: the class probabilities fitted to the colours over windows of the network's input (a guided filter), evaluated at the frame's pixels, so that mask edges follow the frame's
  enabled: true
  radius: 4                # window half-side, in the network's input pixels (320x320)
  eps: 0.0001              # added to the window's colour covariance (colours in [0, 1]): larger, smoother edges
  vegetation_weight: 1.1   # the filtered vegetation score's weight in each pixel's choice of class (1: none; chosen on training and synthetic tuning sets: the model card)
max_lines: 0               # keep the best-scoring lines; 0 = all
precision: fp32            # network arithmetic: fp32; bf16 on CPUs with bfloat16 units (2-5x faster convolutions); int8 with a model calibrated by `agronav quantize`

excess_green:              # vegetation = ExG (2G - R - B) above Otsu and min_exg
  min_exg: 20              # 8-bit ExG floor, so bare soil is not split in two
  detect_sky: true         # smooth blue/grey regions from the top border are sky

rows:                      # crop-row lines by voting over the vegetation mask
  roi_top_fraction: 0.4    # search rows between 0.4 H and the bottom
  working_width: 320       # mask width used for voting
  smoothing_fraction: 0.012
  min_contrast: 0.12       # row density above its rows' mean
  min_separation_fraction: 0.045
  max_tilt_deg: 70.0
  max_rows: 12

vanishing_point:           # learned lines (fused or line model) must agree on the field's vanishing point
  enabled: true
  tolerance_deg: 3.0       # a line agrees when it heads for the point within this angle from its lowest point
  max_row_fraction: 0.5    # a point below half the image height (lines crossing in the near field) is no vanishing point
  min_lines: 3             # fewer lines are kept as they are

horizon:                   # where the classes show the sky: lines at or above the horizon, or along it, are never rows or lane lines
  enabled: true
  min_sky_columns: 0.25    # share of the columns that must see sky above ground for a horizon
  min_depth_fraction: 0.25 # a line's lowest point lies this share of the ground's height below the horizon
  min_angle_deg: 8.0       # and the line meets the horizon at this angle at least

structure_rows:            # no lane otherwise, the horizon in view: rows in the ground's lit structure (bare ridges, tracks), through one point on the horizon
  enabled: true
  max_vegetation_share: 0.1  # only on bare ground: more vegetation below the horizon than this, and the rows are green ones
  max_vegetation_share_first: 0.03  # at most this (bare ground), the structure is read before the method's own lines, then only their fallback
  window_fraction: 0.08    # a pixel is compared across this share of the width at the bottom (less towards the horizon)
  min_contrast: 0.35       # and marked where brighter than its window's mean by this many standard deviations
  skip_fraction: 0.08      # the ground's top share below the horizon (rows too crowded) is left out
  min_alignment_gain: 3.0  # the vanishing point lines the rows up this many times better than the median point on the horizon
  row_contrast: 0.06       # a row's ray is this much denser in marked pixels than the rays around it
  max_rows: 16             # at most this many rows
  min_rows: 4              # and none unless this many (a structure repeats)
  min_separation_fraction: 0.03  # rows this share of the width apart at the bottom, at least
  along_smoothing: 3.0     # the frame is smoothed this much more along the rows than across

curves:                    # row lines refined to their rows' curves (x = a + b y + c y^2); the centerline follows them
  enabled: true
  band_fraction: 0.03      # half width of the band around a line whose vegetation is its row, of the image width
  min_rows: 12             # image rows with row pixels needed for a curve
  max_rms_fraction: 0.6    # the fit's RMS from the row centres, of the band's half width, above which it is refused
  max_spread_fraction: 0.45  # row pixels' mean spread about their centre, of the half width (scatter: 0.58), above which no row
  step_px: 4               # row step of each line's `points`

lane:                      # lane boundaries, centerline, steering
  max_tilt_deg: 75.0       # steeper-than-this lines cannot bound the lane
  top_fraction: 0.6666666666666666  # centerline over rows [2H/3, H)
  min_width_fraction: 0.03
  centerline_step_px: 1
  min_relative_score: 0.0  # a line bounds the lane only if it scores at least this share of the frame's best

tracking:                  # agronav run: the lane's steering tracked over time (a Kalman filter)
  mode: auto               # auto (videos and cameras; each image file on its own) | on | off (every frame alone)
  offset_noise: 0.02       # one frame's offset error, standard deviation (fraction of the width)
  heading_noise_deg: 2.0   # one frame's heading error, degrees
  offset_acceleration: 0.2 # how fast the true offset may change: acceleration std, widths / s^2
  heading_acceleration_deg: 20.0  # the same for the heading, deg / s^2
  gate: 13.8               # outlier gate on the squared normalized innovation (2 dof: 1 good frame in 1000 rejected)
  coast_s: 0.5             # predict through dropouts this long, then the lane is lost
  reacquire_frames: 3      # consecutive agreeing outliers that start a new track
  width_tolerance: 0.3     # a lane this much wider / narrower than the track's (a share of it) is another lane (a missed row), once reacquire_frames lanes made the track's width; 0: off
  lane_margin: 0.1         # the lane last followed is kept while the image's bottom centre is within it or this share of its width beyond a side (a camera swaying over a row keeps its lane); 0: off
  kind_width_tolerance: {structure: 0.45}  # per width kind, another width_tolerance: lanes between rows of the ground's structure (crests, furrows) are placed less exactly
  ground:                  # the same filter on the ground (with a camera: section), in metres
    offset_noise: 0.03     # one frame's cross-track error, standard deviation (m)
    offset_acceleration: 0.3  # lateral acceleration std, m / s^2
    # heading_noise_deg, heading_acceleration_deg, gate, coast_s, reacquire_frames as above (no width or lane margin on the ground)

stops:                     # state "stop" and its reason (agronav run records: state, stop_reason)
  enabled: true            # false: only "lane lost" and "no frames" stop
  corridor_margin: 0.25    # the path ahead: the lane widened by this share of its width on each side
  lookahead_m: 5.0         # how far ahead the path reaches (a calibrated camera) ...
  lookahead_fraction: 0.5  # ... else this share of the way from the frame's bottom to the lane's vanishing point
  min_hazard_pixels: 20    # a person / vehicle in the path: this many connected pixels at least, standing (lowest row) in it
  hazard_frames: 2         # consecutive frames that show it before the stop
  clear_s: 1.0             # seconds without it before the vehicle may go on
  row_bands: 8             # end of row: the path's vegetation in bands, near to far ...
  row_end_ratio: 0.2       # ... falls below this share of the nearest bands' cover to the lookahead
  min_row_cover: 0.05      # ... while the nearest bands still have this much (the vehicle is in the rows)
  row_end_frames: 3        # ... in this many consecutive frames (then it holds until the navigator is reset)
  no_frames_s: 1.0         # a live camera silent this long: stop, "no frames"

# camera:                  # a calibrated camera: records gain ground (tracked cross-track error in metres, heading in degrees)
#   width: 1280            # the frame size the intrinsics are for (other sizes are scaled)
#   height: 720
#   fx: 910.0              # focal lengths and principal point, pixels (cv::calibrateCamera)
#   fy: 912.0
#   cx: 640.5
#   cy: 362.0
#   distortion: [-0.28, 0.09, 0.0, 0.0, -0.01]   # k1 k2 p1 p2 [k3]
#   height_m: 1.2          # above the ground
#   pitch_deg: 30.0        # down from the horizon
#   roll_deg: 0.0          # clockwise as seen from behind
