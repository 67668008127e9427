# A program of its own built against an installed Strata (tests/install/test_install.sh).
cmake_minimum_required(VERSION 3.25)
project(StrataConsumer LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(Strata 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE Strata::hybrid)
