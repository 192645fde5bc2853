# agronav_core: what the classical method needs, and nothing of torch.
agronav_library(agronav_core core
  camera.cpp
  classes.cpp
  cpu_isa.cpp
  frame_source.cpp
  live_source.cpp
  geometry.cpp
  hough_space.cpp
  image_io.cpp
  memory.cpp
  overlay.cpp
  precision.cpp
  process.cpp
  progress.cpp
  threading.cpp
  report/html_report.cpp
  report/svg_charts.cpp
  video_writer.cpp
  classical/crop_rows.cpp
  classical/excess_green.cpp
  classical/structure_mask.cpp
  classical/row_lattice.cpp
  classical/structure_rows.cpp
  classical/vanishing_point.cpp
  nav/ground_steering.cpp
  nav/horizon.cpp
  nav/lane.cpp
  nav/lane_tracker.cpp
  nav/path_corridor.cpp
  nav/row_curve.cpp
  nav/stop_monitor.cpp
)
get_target_property(core_sources agronav_core SOURCES)
agronav_exact_arithmetic(${core_sources})
target_link_libraries(agronav_core PUBLIC ${OpenCV_LIBS} PRIVATE fmt::fmt Threads::Threads)
