# Warning flags shared by every terrafis target.
function(terrafis_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra)
endfunction()
