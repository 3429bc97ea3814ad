# doctest executables, one per area, registered with CTest.
# Tiers: CPU tests always run; GL tests (label gl) need a headless context (skip code 77 when
# none can be made, except under CI=true where that is a failure); UI tests (label ui).
if(EXISTS /usr/include/doctest/doctest.h)
  set(PLUME_DOCTEST_INCLUDE /usr/include)
else()
  message(FATAL_ERROR "Plume tests need doctest: apt-get install doctest-dev")
endif()
get_filename_component(PLUME_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)

add_library(plume_test_main STATIC support/doctest_main.cpp support/test_support.cpp)
target_include_directories(plume_test_main PUBLIC ${PLUME_DOCTEST_INCLUDE} "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(plume_test_main PUBLIC plume_core)
target_compile_definitions(plume_test_main PUBLIC
  PLUME_SHARED_DIR="${PLUME_SHARED_DIR}" PLUME_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PLUME_CLI_PATH="$<TARGET_FILE:plume-cli>")

# Every test's environment. Under PLUME_SANITIZE: the sanitizer runtimes' options (leaks checked,
# the suppressions of tests/sanitize/lsan.supp, stacks printed) and PLUME_SANITIZED=1, with which
# the fault and interrupt tests kill fewer times and allow a sanitized process's slower stop.
set(PLUME_TEST_ENV "PLUME_CACHE_DIR=${CMAKE_BINARY_DIR}/test-cache")
if(PLUME_SANITIZE)
  list(APPEND PLUME_TEST_ENV "PLUME_SANITIZED=1"
       "ASAN_OPTIONS=detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0"
       "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/tests/sanitize/lsan.supp:print_suppressions=0"
       "UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

# plume_add_test(NAME <name> SOURCES <files> [LIBS <libs>] [LABELS <labels>] [ARGS <doctest args>])
function(plume_add_test)
  cmake_parse_arguments(T "" "NAME" "SOURCES;LIBS;LABELS;ARGS" ${ARGN})
  add_executable(${T_NAME} ${T_SOURCES})
  target_link_libraries(${T_NAME} PRIVATE plume_test_main ${T_LIBS} plume_warnings plume_sanitize)
  add_test(NAME ${T_NAME} COMMAND ${T_NAME} ${T_ARGS})
  set_tests_properties(${T_NAME} PROPERTIES SKIP_RETURN_CODE 77 LABELS "${T_LABELS}"
                       ENVIRONMENT "${PLUME_TEST_ENV}")
endfunction()

file(GLOB PLUME_TEST_GROUPS LIST_DIRECTORIES true CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/core/*")
foreach(group_dir ${PLUME_TEST_GROUPS})
  if(IS_DIRECTORY "${group_dir}")
    get_filename_component(group "${group_dir}" NAME)
    file(GLOB group_sources CONFIGURE_DEPENDS "${group_dir}/*.cpp")
    if(group_sources)
      plume_add_test(NAME test_${group} SOURCES ${group_sources} LABELS cpu)
    endif()
  endif()
endforeach()

file(GLOB PLUME_GL_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/gl/*.cpp")
if(PLUME_GL_TESTS)
  plume_add_test(NAME test_gl SOURCES ${PLUME_GL_TESTS} LIBS plume_headless LABELS gl)
endif()

file(GLOB PLUME_CLI_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp")
if(PLUME_CLI_TESTS)
  plume_add_test(NAME test_cli SOURCES ${PLUME_CLI_TESTS} LABELS cli)
  add_dependencies(test_cli plume-cli)
endif()

# Real plume-cli processes killed and interrupted (label fault; scripts/fault-test.sh at length).
file(GLOB PLUME_FAULT_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/fault/*.cpp")
if(PLUME_FAULT_TESTS)
  plume_add_test(NAME test_fault SOURCES ${PLUME_FAULT_TESTS} LABELS fault)
  add_dependencies(test_fault plume-cli)
  set_tests_properties(test_fault PROPERTIES TIMEOUT 1800)
  if(NOT PLUME_SANITIZE)
    # Alone: it bounds how soon a SIGINT stops a command (1 s), which a test beside it on the
    # same two cores would stretch. (Under the sanitizers the bound is scaled instead.)
    set_tests_properties(test_fault PROPERTIES RUN_SERIAL TRUE)
  endif()
endif()

if(PLUME_BUILD_APP)
  file(GLOB PLUME_UI_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/ui/*.cpp")
  if(PLUME_UI_TESTS)
    plume_add_test(NAME test_ui SOURCES ${PLUME_UI_TESTS} LIBS plume_ui LABELS ui)
  endif()
  # The app driven by a replay under Xvfb (label app): plume and plume-cli end to end.
  file(GLOB PLUME_APP_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp")
  if(PLUME_APP_TESTS)
    plume_add_test(NAME test_app SOURCES ${PLUME_APP_TESTS} LABELS app ARGS -tce=*killed*)
    target_compile_definitions(test_app PRIVATE PLUME_APP_PATH="$<TARGET_FILE:plume>")
    add_dependencies(test_app plume plume-cli)
    # The app killed while it saves and autosaves is a fault test of its own.
    set_tests_properties(test_app PROPERTIES TIMEOUT 900)
    add_test(NAME test_app_fault COMMAND test_app -tc=*killed*)
    set_tests_properties(test_app_fault PROPERTIES SKIP_RETURN_CODE 77 LABELS "app;fault" TIMEOUT 900
                         ENVIRONMENT "${PLUME_TEST_ENV}")
  endif()
endif()

# The sanitizer build's leak check of a whole run (issue 18): LeakSanitizer fails the process at
# exit (status 23) when anything it allocated is unreachable and not suppressed. Features 256 px
# wide and a 512 px canvas: every stage of the run at a quarter of the default's pixels (the
# default run takes 540 s sanitized, this one about 90 s).
if(PLUME_SANITIZE)
  add_test(NAME leak_check_run
           COMMAND plume-cli -q run "builtin:rising-smoke?res=32&frames=12" --width 256 --canvas 512 --force --out "${CMAKE_BINARY_DIR}/leak-check")
  set_tests_properties(leak_check_run PROPERTIES LABELS "sanitize" TIMEOUT 1800 ENVIRONMENT "${PLUME_TEST_ENV}")
endif()
