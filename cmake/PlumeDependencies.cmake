# Finds every dependency from Debian 12 packages. Each failure names the package to install
# (scripts/install-deps.sh installs them all).
find_package(PkgConfig REQUIRED)

macro(plume_require_pkg prefix module debpkg)
  pkg_check_modules(${prefix} IMPORTED_TARGET ${module})
  if(NOT ${prefix}_FOUND)
    message(FATAL_ERROR "Plume needs ${module}: apt-get install ${debpkg}")
  endif()
endmacro()

# OpenVDB's FindOpenVDB.cmake lives in the package's own cmake folder.
foreach(dir /usr/lib/x86_64-linux-gnu/cmake/OpenVDB /usr/lib/cmake/OpenVDB /usr/local/lib/cmake/OpenVDB)
  if(EXISTS "${dir}/FindOpenVDB.cmake")
    list(APPEND CMAKE_MODULE_PATH "${dir}")
  endif()
endforeach()
find_package(OpenVDB REQUIRED)
find_package(TBB REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(doctest QUIET)

# OpenImageIO's CMake package is broken on Debian 12: use its pkg-config file.
plume_require_pkg(OIIO OpenImageIO libopenimageio-dev)
# OpenEXR directly: feature frames are read channel by channel into planar buffers.
plume_require_pkg(OPENEXR OpenEXR libopenexr-dev)
plume_require_pkg(OSMESA osmesa libosmesa6-dev)
plume_require_pkg(FFTW3F fftw3f libfftw3-dev)
# The structural VDB check decodes the topology's compressed chunks itself (vdb_structure.cpp).
plume_require_pkg(BLOSC blosc libblosc-dev)
plume_require_pkg(ZLIB_PC zlib zlib1g-dev)
if(PLUME_BUILD_APP)
  plume_require_pkg(GLFW glfw3 libglfw3-dev)
  plume_require_pkg(IMGUI imgui "libimgui-dev libstb-dev")
endif()

# GL loader generated at build time by Debian's python3-glad (no network: --reproducible).
find_program(PLUME_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PLUME_SYSTEM_PYTHON)
  message(FATAL_ERROR "Plume needs /usr/bin/python3 with glad: apt-get install python3-glad")
endif()
execute_process(COMMAND ${PLUME_SYSTEM_PYTHON} -c "import glad" RESULT_VARIABLE _glad_rc OUTPUT_QUIET ERROR_QUIET)
if(NOT _glad_rc EQUAL 0)
  message(FATAL_ERROR "Plume needs the glad generator for /usr/bin/python3: apt-get install python3-glad")
endif()
