# plume_embed_files(TARGET <lib> NAMESPACE <ns> FILES <f>...): compiles the files' bytes into a
# static library exposing `std::string_view <ns>::find(std::string_view name)` (name = file name).
function(plume_embed_files)
  cmake_parse_arguments(E "" "TARGET;NAMESPACE" "FILES" ${ARGN})
  set(out "${CMAKE_CURRENT_BINARY_DIR}/${E_TARGET}_embedded.cpp")
  add_custom_command(
    OUTPUT "${out}"
    COMMAND ${CMAKE_COMMAND} -DOUT=${out} -DNAMESPACE=${E_NAMESPACE} "-DFILES=${E_FILES}"
            -P "${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake"
    DEPENDS ${E_FILES} "${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake"
    COMMENT "Embedding ${E_TARGET}" VERBATIM)
  add_library(${E_TARGET} STATIC "${out}")
  set_target_properties(${E_TARGET} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
