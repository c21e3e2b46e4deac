cmake_minimum_required(VERSION 3.18)
project(hexmag VERSION 0.1 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(HEXMAG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(HEXMAG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(CGAL REQUIRED)
find_package(TetGen REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
find_package(CHOLMOD REQUIRED)
# Threads for the corner-energy evaluations of the untangler/optimizer (Debian libtbb-dev).
find_package(TBB REQUIRED)
find_package(GTest REQUIRED)

# Data shipped with the project or unpacked by scripts/setup; tests find it here.
set(HEXMAG_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/.cache/data CACHE PATH "libcgal-demo data folder")
set(HEXMAG_SHARED_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../shared CACHE PATH "project shared/ folder")

add_subdirectory(mesher)
add_subdirectory(fem)
add_subdirectory(adapt)
add_subdirectory(cli)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
