# tcestd_test_program(VAR TARGET): the path a test script is handed to run TARGET. Natively
# the program itself. In a cross build (cmake/toolchain-aarch64-linux-gnu.cmake) CTest runs
# a test program under CMAKE_CROSSCOMPILING_EMULATOR only when the program is the test's own
# command; a script that runs a built program gets a wrapper beside the tests,
# emulated/TARGET, that execs the program under the emulator, so that binfmt_misc is not
# needed. TARGET may be defined later in the directory.
function(tcestd_test_program var target)
  if(CMAKE_CROSSCOMPILING_EMULATOR)
    list(JOIN CMAKE_CROSSCOMPILING_EMULATOR " " emulator)
    set(wrapper ${CMAKE_CURRENT_BINARY_DIR}/emulated/${target})
    file(GENERATE OUTPUT ${wrapper}
         CONTENT "#!/bin/sh\nexec ${emulator} \"$<TARGET_FILE:${target}>\" \"$@\"\n"
         FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                          WORLD_READ WORLD_EXECUTE)
    set(${var} ${wrapper} PARENT_SCOPE)
  else()
    set(${var} $<TARGET_FILE:${target}> PARENT_SCOPE)
  endif()
endfunction()
