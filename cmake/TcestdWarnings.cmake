# One warnings function applied per target (spdlog's habit), so third-party code is unaffected.
function(tcestd_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
  if(TCESTD_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()
