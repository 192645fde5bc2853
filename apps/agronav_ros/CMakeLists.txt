# The ROS 1 node, built where Debian's ROS packages are (pkg-config roscpp,
# cv_bridge): scripts/setup.sh installs them. Raw images only: Debian's
# image_transport has no usable pkg-config file (its pluginlib.pc is missing).
if(CMAKE_CROSSCOMPILING)
  message(STATUS "agronav_ros: not built when cross-compiling (pkg-config would find the host's ROS)")
  return()
endif()
find_package(PkgConfig)
if(PKG_CONFIG_FOUND)
  pkg_check_modules(ROS IMPORTED_TARGET GLOBAL roscpp cv_bridge)
endif()
if(NOT ROS_FOUND)
  message(STATUS "agronav_ros: not built (no roscpp or cv_bridge: apt-get install ros-core libroscpp-dev "
                 "libcv-bridge-dev libsensor-msgs-dev libgeometry-msgs-dev libstd-msgs-dev)")
  return()
endif()
set(AGRONAV_ROS_FOUND ON PARENT_SCOPE)

# The node's parts that need no running ROS master (tested apart).
add_library(agronav_ros_parts STATIC image_message.cpp node_parameters.cpp velocity_command.cpp)
target_include_directories(agronav_ros_parts PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(agronav_ros_parts PUBLIC agronav PkgConfig::ROS yaml-cpp fmt::fmt)
set_target_properties(agronav_ros_parts PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_executable(agronav_ros main.cpp navigator_node.cpp)
set_target_properties(agronav_ros PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(agronav_ros PRIVATE agronav_ros_parts)
# Installed as a ROS package too: share/agronav/package.xml, the launch
# file, and a link to the node inside the package's folder, where roslaunch
# and rosrun look for a package's programs.
install(TARGETS agronav_ros RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/agronav)
install(FILES launch/agronav.launch DESTINATION ${CMAKE_INSTALL_DATADIR}/agronav/launch)
install(CODE "file(CREATE_LINK ../../${CMAKE_INSTALL_BINDIR}/agronav_ros
                \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/agronav/agronav_ros SYMBOLIC)")
