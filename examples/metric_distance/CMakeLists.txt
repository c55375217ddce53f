# A project of a lab's own that uses a fitted plm metric through the installed
# CMake package: cmake -S . -B build -DCMAKE_PREFIX_PATH=<plm install prefix>
cmake_minimum_required(VERSION 3.25)
project(metric_distance LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(plm REQUIRED)
add_executable(metric_distance main.cpp)
target_link_libraries(metric_distance PRIVATE plm::metric)
