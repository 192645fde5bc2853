# Five libraries, one folder each, their dependencies pointing down:
#
#   agronav_tools     tools/    data sets, evaluation, synthetic fields, training, benchmarks
#     agronav_models  models/   segmentation and line networks, the fused network (torch)
#       agronav_nn    nn/       layers, their inference form, model archives, kernels per route
#       agronav       runtime/  the pipeline, the navigator, the models' interfaces: no torch
#         agronav_core core/    geometry, classes, camera, image I/O, threads, classical
#                               segmentation and rows, lane and steering: no torch
#
# agronav opens agronav_models when a learned model is first loaded, so a
# program on the classical method loads no torch.
#
# Public headers: include/agronav (the runtime API: core and agronav) and
# include/agronav/tools (the tools API). Headers under src/ are internal; each
# library reaches them by their path under src/ (e.g. "nn/layers.hpp").
include(GNUInstallDirs)

# A library of the project: internal headers by their path under src/, the
# public headers in the build and installed trees, exported as agronav::<export_name>.
function(agronav_library target export_name)
  add_library(${target} ${ARGN})
  add_library(agronav::${export_name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${export_name} VERSION ${PROJECT_VERSION}
                                             SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(${target}
    PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${PROJECT_SOURCE_DIR}/src)
endfunction()

# The torch-free geometry is bit-exact to its references (numpy, the DHT's
# Python): no FMA contraction, which aarch64's baseline would otherwise do
# (x86-64's has no FMA). Measured: RescaleLine one pixel off under qemu.
function(agronav_exact_arithmetic)
  set_property(SOURCE ${ARGN} APPEND PROPERTY COMPILE_OPTIONS "-ffp-contract=off")
endfunction()

add_subdirectory(core)
add_subdirectory(nn)
add_subdirectory(runtime)
add_subdirectory(models)
add_subdirectory(tools)
