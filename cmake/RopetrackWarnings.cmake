# Strict warnings for the project's own targets only (not for generated or third-party code).
function(ropetrack_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Werror)
endfunction()
