# agronav_nn: the network runtime on libtorch and oneDNN. The kernels keep a
# plain reference route (kernels/), each built per x86 route where it is a
# compiler-vectorised loop (routed_loop.hpp); the AVX-512 lanes are in kernels/x86.
agronav_library(agronav_nn nn
  activation.cpp
  inference_convolution.cpp
  kernel_route.cpp
  layers.cpp
  model_archive.cpp
  packed_int8_weights.cpp
  process.cpp
  threading.cpp
  kernels/add_resized.cpp
  kernels/argmax_of_resized.cpp
  kernels/bilinear_taps.cpp
  kernels/channel_mean.cpp
  kernels/clamp_in_place.cpp
  kernels/classified_up_step.cpp
  kernels/depthwise_nhwc.cpp
  kernels/excitation_scale.cpp
  kernels/int8_weights.cpp
  kernels/quantized_map.cpp
)
# The depthwise loop is auto-vectorized; -O3 lets GCC unroll and vectorize it fully.
set_source_files_properties(kernels/depthwise_nhwc.cpp PROPERTIES COMPILE_OPTIONS "-O3")
# GCC's -O3 unroll-and-jam pairs the label pass's class loop and leaves the
# pair scalar: 2x slower than its vectorized select (clang has no such pass).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(kernels/argmax_of_resized.cpp PROPERTIES COMPILE_OPTIONS "-fno-loop-unroll-and-jam")
endif()
target_include_directories(agronav_nn PRIVATE ${DNNL_INCLUDE_DIR})
# at::parallel_for is a header template over OpenMP (libtorch's backend): a
# file built without OpenMP runs its "parallel" loops on one thread.
target_link_libraries(agronav_nn
  PUBLIC agronav_core
  PRIVATE ${TORCH_LIBRARIES} ${DNNL_LIBRARY} fmt::fmt Threads::Threads OpenMP::OpenMP_CXX)
