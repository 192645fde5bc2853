# agronav_nn: the network runtime on libtorch and oneDNN. The kernels keep a
# plain reference route (kernels/), each built per x86 route where it is a
# compiler-vectorised loop (routed_loop.hpp); their AVX-512 intrinsics are in
# kernels/x86/, one file beside each kernel, built on x86 only.
agronav_library(agronav_nn nn
  activation.cpp
  inference_convolution.cpp
  kernel_route.cpp
  layers.cpp
  model_archive.cpp
  packed_int8_weights.cpp
  sharded_dropout.cpp
  synchronized_batch_norm.cpp
  torch_threads.cpp
  kernels/add_resized.cpp
  kernels/argmax_of_resized.cpp
  kernels/bilinear_taps.cpp
  kernels/channel_mean.cpp
  kernels/clamp_in_place.cpp
  kernels/classified_up_step.cpp
  kernels/depthwise_nhwc.cpp
  kernels/excitation_scale.cpp
  kernels/guided_filter.cpp
  kernels/int8_weights.cpp
  kernels/quantized_map.cpp
)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(agronav_nn PRIVATE
    kernels/x86/add_resized_avx512.cpp
    kernels/x86/argmax_of_resized_avx512.cpp
    kernels/x86/channel_mean_avx512.cpp
    kernels/x86/classified_up_step_avx512.cpp
    kernels/x86/depthwise_nhwc_avx512.cpp
    kernels/x86/excitation_scale_avx512.cpp
    kernels/x86/int8_weights_avx512.cpp
    kernels/x86/quantized_map_avx512.cpp)
endif()
# The depthwise loops are unrolled and vectorised; -O3 lets GCC do it fully.
set_source_files_properties(kernels/depthwise_nhwc.cpp kernels/x86/depthwise_nhwc_avx512.cpp PROPERTIES COMPILE_OPTIONS "-O3")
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
