# Per-target warning and sanitizer settings (PRIVATE: nothing here leaks into consumers' flags).
function(dishload_set_warnings target)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
                           $<$<BOOL:${DISHLOAD_WERROR}>:-Werror>)
  elseif(MSVC)
    target_compile_options(${target} PRIVATE /W4 $<$<BOOL:${DISHLOAD_WERROR}>:/WX>)
  endif()
endfunction()

if(DISHLOAD_SANITIZE)
  if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
    add_link_options(-fsanitize=address,undefined)
  else()
    message(WARNING "DISHLOAD_SANITIZE is only supported with GCC or Clang")
  endif()
endif()
