cmake_minimum_required(VERSION 3.25)
project(virtual_soil_lab LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
endif()

option(VSL_NATIVE "Tune for this CPU (-march=native); results then differ bitwise between CPUs" OFF)

# Bit-reproducibility: no FMA contraction, no fast-math, so the same binary gives the same bits
# for any thread count, and a checkpoint resumes identically.
add_compile_options(-Wall -Wextra -ffp-contract=off)
if(VSL_NATIVE)
    add_compile_options(-march=native)
endif()

# No CPPHTTPLIB_LISTEN_BACKLOG here: vsl links Debian's compiled libcpp-httplib.so, whose
# listen() was built with a backlog of 5, so the server listens again with its own
# (service/http/gated_server.cpp).

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(Catch2 2 REQUIRED)
find_package(Threads REQUIRED)
# NLopt's derivative-free local methods drive the calibration campaigns (jobs/calibration.cpp).
# Debian's libnlopt-cxx-dev (the C++ API, nlopt.hpp) installs its package as NLopt under
# cmake/nlopt_cxx, beside the C library's of the same name: this picks the C++ one.
find_package(NLopt 2.7 REQUIRED CONFIG PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx
             NO_DEFAULT_PATH)

enable_testing()
include(Catch)

add_subdirectory(engine)
foreach(layer jobs db analysis service regress)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt)
        add_subdirectory(${layer})
    endif()
endforeach()
add_subdirectory(apps)
add_subdirectory(bench)
add_subdirectory(tests)
