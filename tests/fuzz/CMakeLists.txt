# libFuzzer targets for Plume's readers (PLUME_FUZZ=ON, clang): one executable per reader, each
# run by scripts/fuzz.sh over its seed corpus in tests/fuzz/corpus/TARGET/.
function(plume_fuzz_target target library)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_include_directories(fuzz_${target} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(fuzz_${target} PRIVATE ${library} plume_sanitize)
  target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endfunction()

foreach(target vdb scene_file annotations obj style image project release)
  plume_fuzz_target(${target} plume_core)
endforeach()
# The replay reader lives with the app (ui/replay.cpp).
if(TARGET plume_ui)
  plume_fuzz_target(replay plume_ui)
endif()
