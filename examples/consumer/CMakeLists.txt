# A program that uses the installed sjacert package (not its build tree):
#   cmake -S examples/consumer -B consumer -DCMAKE_PREFIX_PATH=<install prefix>
#   cmake --build consumer && consumer/certify_nominal
cmake_minimum_required(VERSION 3.25)
project(sjacert_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(sjacert CONFIG REQUIRED)
add_executable(certify_nominal certify_nominal.cpp)
target_link_libraries(certify_nominal PRIVATE sjacert::sjacert)
