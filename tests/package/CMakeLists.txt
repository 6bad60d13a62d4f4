# The libraries as another CMake or pkg-config project uses them; the man pages.
add_test(NAME package_consumer COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer.sh ${PROJECT_BINARY_DIR})
add_test(NAME package_man_pages COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/man_pages.sh ${PROJECT_BINARY_DIR}
         ${PROJECT_SOURCE_DIR})
set_tests_properties(package_consumer package_man_pages PROPERTIES LABELS package)
