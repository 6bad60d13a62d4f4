# A project outside tcestd that uses its installed libraries (tests/package/consumer.sh).
cmake_minimum_required(VERSION 3.22)
project(tcestd_consumer LANGUAGES CXX)
find_package(tcestd 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tcestd::estimators tcestd::can)
