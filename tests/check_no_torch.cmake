# Fails when one of FILES (a ;-list) needs libtorch, libc10, oneDNN or OpenMP,
# or one of our libraries that does (agronav_nn, agronav_models,
# agronav_tools): the torch-free layers must stay so. Reads the dynamic
# section with objdump.
foreach(file IN LISTS FILES)
  execute_process(COMMAND objdump -p ${file} OUTPUT_VARIABLE dynamic RESULT_VARIABLE status)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "objdump -p ${file} failed (${status})")
  endif()
  string(REGEX MATCHALL "NEEDED +[^\n]+" needed "${dynamic}")
  foreach(entry IN LISTS needed)
    if(entry MATCHES "lib(torch|c10|dnnl|gomp|agronav_nn|agronav_models|agronav_tools)")
      message(FATAL_ERROR "${file} needs ${entry}: agronav_core, agronav and the program must not depend on torch, "
                          "oneDNN or OpenMP")
    endif()
  endforeach()
  message(STATUS "${file}: ${needed}")
endforeach()
