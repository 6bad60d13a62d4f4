# gendrive: a small kinematic drive generator for the foundation (demo, golden test, benchmark
# logs). It shares the codec and the configuration loader, not the estimators.
add_executable(tcestd-gendrive gendrive.cpp)
target_link_libraries(tcestd-gendrive PRIVATE tcestd::config tcestd::can fmt::fmt)
tcestd_warnings(tcestd-gendrive)
