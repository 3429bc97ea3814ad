# Benchmarks: plain executables printing tables (never timed assertions). Every bench links the
# headless GL context seam, so any of them may paint (bench_paint, bench_render).
file(GLOB PLUME_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src ${PLUME_BENCH_SOURCES})
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  target_link_libraries(${name} PRIVATE plume_core plume_headless plume_warnings)
  # Synthetic inputs shared with the tests (tests/support/synthetic_strokes.h).
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/tests")
endforeach()
