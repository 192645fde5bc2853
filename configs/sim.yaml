# agronav sim --config configs/sim.yaml: a closed-loop drive down a synthetic
# field (include/agronav/tools/simulation.hpp). Flags given on the command
# line override these keys.
output_dir: agronav-sim
seed: 1                 # the field, its hazards and the vehicle's start
length_m: 100           # of the rows; the headland follows (the drive ends with the stop there)
speed_mps: 1.0
fps: 10                 # camera frames per second: the navigator's and the controller's rate
size: [640, 360]        # camera frames, [width, height]
wheelbase_m: 1.2        # kinematic bicycle model
max_steer_deg: 35
pursuit_m: 1.5          # pure pursuit on the tracked ground lane: look this far along it
hazards: 2              # people walking into the lane and tractors crossing it, spread along the field
write_video: true       # sim.mp4: the annotated frames
navigator_config: run.yaml   # the navigator (method, model, tracking, stops); the camera is the simulated one
