# A project outside kcgmm that uses the installed library through
# find_package and links kcgmm::core alone (tests/consumer/consumer_test.sh).
cmake_minimum_required(VERSION 3.25)
project(kcgmm_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(kcgmm 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE kcgmm::core)
