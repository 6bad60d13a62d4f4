# tcsim: the plant simulator (docs/tcsim.md), the project's test track. The plant is a library so
# the tests can drive it; it shares the CAN codec and the configuration loader (for layouts
# and nominal values), never the estimators' code.
add_library(tcestd_tcsim
  src/actuator.cpp
  src/vehicle.cpp
  src/family_plant.cpp
  src/family_bus.cpp
  src/family_dbc.cpp
  src/family_description.cpp
  src/family_design.cpp
  src/scenario.cpp
  src/simulator.cpp
  src/driver.cpp
  src/ecu_sensors.cpp
  src/can_bus.cpp
  src/truth_row.cpp)
add_library(tcestd::tcsim ALIAS tcestd_tcsim)
target_include_directories(tcestd_tcsim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(tcestd_tcsim PUBLIC tcestd::can tcestd::config Eigen3::Eigen PRIVATE yaml-cpp)
tcestd_warnings(tcestd_tcsim)

add_executable(tcsim src/main.cpp)
target_link_libraries(tcsim PRIVATE tcestd::tcsim)
target_compile_definitions(tcsim PRIVATE TCSIM_SCENARIO_DIR="${CMAKE_CURRENT_SOURCE_DIR}/scenarios"
  TCSIM_EXAMPLE_CONFIG="${PROJECT_SOURCE_DIR}/config/examples/example_4wd.yaml")
tcestd_warnings(tcsim)
