# The kernel: a static library that knows nothing of Python or Blender.
add_library(pip_kernel STATIC
  src/polyhedron.cpp
  src/self_intersection.cpp
  src/solid.cpp
  src/near_sums.cpp
  src/gauss_map.cpp
  src/overlay.cpp
  src/split_faces.cpp
  src/combine.cpp
  src/local_support.cpp
  src/sphere_index.cpp
  src/general.cpp
  src/interpolate.cpp
  src/boundary.cpp
  src/measures.cpp
  src/bent_split.cpp
  src/convex_pieces.cpp
  src/mesh_edges.cpp
  src/hash.cpp
  src/looks.cpp
  src/progress.cpp
  src/hull.cpp
  src/face_match.cpp
)
target_include_directories(pip_kernel PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# OpenMesh is private: no public header includes it (src/mesh.hpp holds the mesh type). Threads: the exact
# solid classifies its pieces in threads (solid.cpp).
find_package(Threads REQUIRED)
target_link_libraries(pip_kernel PUBLIC glm::glm Boost::headers Threads::Threads PRIVATE OpenMeshCore)
target_compile_options(pip_kernel PRIVATE -Wall -Wextra -Wpedantic -Wno-pedantic)
target_compile_definitions(pip_kernel PUBLIC GLM_FORCE_XYZW_ONLY _USE_MATH_DEFINES)

if(PIP_BUILD_PYTHON)
  # Build for the interpreter Blender runs on (Debian's /usr/bin/python3), not the one first on PATH.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(pipcore bindings/pipcore.cpp bindings/looks.cpp)
  target_link_libraries(pipcore PRIVATE pip_kernel)
  target_compile_definitions(pipcore PRIVATE PIP_VERSION="${PROJECT_VERSION}")
endif()

if(PIP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  file(GLOB PIP_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(pip_tests ${PIP_TEST_SOURCES})
  target_link_libraries(pip_tests PRIVATE pip_kernel GTest::gtest GTest::gtest_main)
  target_include_directories(pip_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)  # tests of private helpers
  include(GoogleTest)
  gtest_discover_tests(pip_tests DISCOVERY_TIMEOUT 60)
endif()

# libFuzzer target (clang only): cmake -B build-fuzz -DPIP_BUILD_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++
if(PIP_BUILD_FUZZ)
  add_executable(fuzz_pip fuzz/fuzz_pip.cpp tests/shapes.cpp)
  target_link_libraries(fuzz_pip PRIVATE pip_kernel)
  target_compile_options(fuzz_pip PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_pip PRIVATE -fsanitize=fuzzer,address,undefined)
endif()
