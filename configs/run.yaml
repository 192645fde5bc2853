# Options of `agronav run` (classical method). Every key is optional; the
# values here are the defaults. Pass with: agronav run --config configs/run.yaml
method: classical          # classical | learned (learned needs seg_model)
analysis_width: 640        # wider frames are analysed at this width
seg_model: ""              # learned: a model file from `agronav train seg`
seg_input_width: 640       # learned: the width the network sees
line_model: ""             # a Deep Hough model from `agronav train lines` (else crop-row voting)
line_threshold: 0.1        # its Hough-map probability threshold (Agronav: 0.1)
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

lane:                      # lane boundaries, centerline, steering
  max_tilt_deg: 75.0       # steeper-than-this lines cannot bound the lane
  top_fraction: 0.6666666666666666  # centerline over rows [2H/3, H)
  min_width_fraction: 0.03
  centerline_step_px: 1
