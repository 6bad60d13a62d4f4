add_subdirectory(gendrive)
