# tcestd::estimators — the algorithms of Chapters 2-6. Eigen only: no I/O, no logging.
add_library(tcestd_estimators
  src/tire_radius.cpp
  src/vehicle_speed.cpp
  src/clutch_state.cpp
  src/ctm1.cpp
  src/compensation.cpp
  src/converter.cpp
  src/ekf_ui.cpp
  src/pipeline.cpp
  src/actuator_model.cpp
  src/friction.cpp
  src/trigger.cpp
  src/adaptive.cpp
  src/backstepping.cpp
  src/direct.cpp
  src/touchpoint_stage.cpp
  src/identify.cpp
  src/mu_direct.cpp
  src/adaptive_table.cpp
  src/torque_fusion.cpp)
add_library(tcestd::estimators ALIAS tcestd_estimators)
target_include_directories(tcestd_estimators PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(tcestd_estimators PUBLIC Eigen3::Eigen)
target_compile_features(tcestd_estimators PUBLIC cxx_std_20)
tcestd_warnings(tcestd_estimators)
