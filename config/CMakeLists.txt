# tcestd::config — YAML schema, loading and validation into the estimators' Params.
add_library(tcestd_config
  src/bounded_file.cpp
  src/units.cpp
  src/yaml_map.cpp
  src/layers.cpp
  src/protected_layout.cpp
  src/readers.cpp
  src/dbc_sources.cpp
  src/dbc_lookup.cpp
  src/can.cpp
  src/tick.cpp
  src/inputs.cpp
  src/integrity.cpp
  src/vehicle.cpp
  src/actuator.cpp
  src/estimators.cpp
  src/touchpoint.cpp
  src/friction.cpp
  src/cam_reference.cpp
  src/outputs.cpp
  src/output_messages.cpp
  src/output_protection.cpp
  src/live.cpp
  src/logging.cpp
  src/shared_parameters.cpp
  src/loader.cpp)
add_library(tcestd::config ALIAS tcestd_config)
target_include_directories(tcestd_config PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tcestd_config PUBLIC tcestd::can tcestd::estimators PUBLIC yaml-cpp)
tcestd_warnings(tcestd_config)
