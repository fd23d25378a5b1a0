# A tiny out-of-tree project that uses the installed lcv package exactly as a robot project would:
#   cmake -S tests/consumer -B <dir> -DCMAKE_PREFIX_PATH=<lcv install prefix>
# Built by toolchains/run_tests.sh against build/host-install (it is not part of the lcv build).
cmake_minimum_required(VERSION 3.22)
project(lcv_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(lcv 0.1 REQUIRED)

add_executable(lcv_consumer main.cpp)
target_link_libraries(lcv_consumer PRIVATE lcv::lcv)
