add_subdirectory(gendrive)
add_subdirectory(tcsim)
