# The libraries as another CMake or pkg-config project uses them.
add_test(NAME package_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer.sh ${PROJECT_BINARY_DIR})
set_tests_properties(package_consumer PROPERTIES LABELS package)
