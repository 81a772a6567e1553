# Compiler settings every persona target shares: warnings (errors in CI) and optional sanitizers.

set(PERSONA_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
    -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wimplicit-fallthrough)
if(PERSONA_WERROR)
  list(APPEND PERSONA_WARNINGS -Werror)
  # GCC 12 reports null dereferences and overlapping copies inside libstdc++'s std::string and
  # std::vector after inlining (GCC bug 105329 and its kin): false positives that come and go with
  # unrelated code (a vector<string> growing in CLI11's option parsing, vector::assign of structs
  # holding strings). They stay visible as warnings; an error for them fails builds at random.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    list(APPEND PERSONA_WARNINGS -Wno-error=restrict -Wno-error=null-dereference)
  endif()
endif()

if(PERSONA_SANITIZE AND PERSONA_TSAN)
  message(FATAL_ERROR "PERSONA_SANITIZE (ASan + UBSan) and PERSONA_TSAN cannot share a build")
endif()
if(PERSONA_TSAN)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(PERSONA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# persona_target_defaults(<target>): apply the project's warning flags to a target of ours.
function(persona_target_defaults target)
  target_compile_options(${target} PRIVATE $<$<COMPILE_LANGUAGE:CXX>:${PERSONA_WARNINGS}>)
endfunction()
