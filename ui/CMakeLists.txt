# plume_ui: app state, panels, background jobs, the GLFW window context and the Dear ImGui
# backends. The only library that links GLFW and ImGui; plume_core stays free of both.
#
# Debian's libimgui-dev ships ImGui 1.86's core as a library but its GLFW and OpenGL3 backends
# only as example sources: they are compiled here, unmodified, from where the package puts them.
set(PLUME_IMGUI_BACKEND_DIR "/usr/share/doc/libimgui-dev/examples/backends" CACHE PATH
    "Folder holding Dear ImGui's imgui_impl_glfw.cpp and imgui_impl_opengl3.cpp")
foreach(backend imgui_impl_glfw.cpp imgui_impl_opengl3.cpp)
  if(NOT EXISTS "${PLUME_IMGUI_BACKEND_DIR}/${backend}")
    message(FATAL_ERROR "Plume's UI needs ${PLUME_IMGUI_BACKEND_DIR}/${backend}: apt-get install libimgui-dev")
  endif()
endforeach()

add_library(plume_imgui_backends STATIC
  "${PLUME_IMGUI_BACKEND_DIR}/imgui_impl_glfw.cpp"
  "${PLUME_IMGUI_BACKEND_DIR}/imgui_impl_opengl3.cpp")
target_include_directories(plume_imgui_backends PUBLIC /usr/include/imgui/backends)
target_compile_definitions(plume_imgui_backends PUBLIC IMGUI_DISABLE_OBSOLETE_FUNCTIONS)
target_link_libraries(plume_imgui_backends PUBLIC PkgConfig::IMGUI PkgConfig::GLFW ${CMAKE_DL_LIBS})

file(GLOB PLUME_UI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(plume_ui STATIC ${PLUME_UI_SOURCES})
target_include_directories(plume_ui PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(plume_ui
  PUBLIC plume_core plume_imgui_backends PkgConfig::IMGUI PkgConfig::GLFW
  PRIVATE plume_warnings plume_sanitize)
target_compile_definitions(plume_ui PRIVATE PLUME_VERSION="${PROJECT_VERSION}")
