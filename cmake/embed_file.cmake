# Turns a file into a C++ source that returns its bytes, so that the library can write it without
# the file beside it (the HTML player's three.js and its own HTML/JS).
#   cmake -DINPUT=file -DOUTPUT=out.cc -DFUNCTION=name -P embed_file.cmake
# defines `std::string_view mib::embedded::FUNCTION()` (declared in src/offline/embedded_files.h).
# Run at build time by mib_embed_file (below, when included), so edits to the file rebuild it.
if(CMAKE_SCRIPT_MODE_FILE)
  file(READ "${INPUT}" hex HEX)
  string(LENGTH "${hex}" hex_length)
  math(EXPR size "${hex_length} / 2")
  # 32 bytes a line (CMake's regular expressions have no {n}); a trailing 0 keeps the array
  # non-empty for an empty file.
  string(REPEAT "[0-9a-f]" 64 line)
  string(REGEX REPLACE "(${line})" "\\1\n" hex "${hex}")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  get_filename_component(input_name "${INPUT}" NAME)
  file(WRITE "${OUTPUT}.tmp"
    "// Generated from ${input_name} by cmake/embed_file.cmake; do not edit.\n"
    "#include <string_view>\n\n"
    "namespace mib::embedded {\n"
    "namespace {\n"
    "const unsigned char kBytes[] = {\n${bytes}0};\n"
    "}  // namespace\n\n"
    "std::string_view ${FUNCTION}() {\n"
    "  return {reinterpret_cast<const char*>(kBytes), ${size}};\n"
    "}\n\n"
    "}  // namespace mib::embedded\n")
  file(RENAME "${OUTPUT}.tmp" "${OUTPUT}")
  return()
endif()

# mib_embed_file(TARGET target INPUT file FUNCTION name): adds the generated source to `target`.
function(mib_embed_file)
  cmake_parse_arguments(ARG "" "TARGET;INPUT;FUNCTION" "" ${ARGN})
  set(output "${CMAKE_CURRENT_BINARY_DIR}/embedded/${ARG_FUNCTION}.cc")
  add_custom_command(
    OUTPUT "${output}"
    COMMAND ${CMAKE_COMMAND} -DINPUT=${ARG_INPUT} -DOUTPUT=${output} -DFUNCTION=${ARG_FUNCTION}
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake
    DEPENDS "${ARG_INPUT}" "${PROJECT_SOURCE_DIR}/cmake/embed_file.cmake"
    COMMENT "Embedding ${ARG_INPUT}"
    VERBATIM)
  target_sources(${ARG_TARGET} PRIVATE "${output}")
endfunction()
