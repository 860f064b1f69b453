# A CMake consumer of the installed libtbn, built by CI:
#   cmake -S tests/cmake -B BUILD -DCMAKE_PREFIX_PATH=PREFIX && cmake --build BUILD && BUILD/use_tbn
cmake_minimum_required(VERSION 3.13)
project(use_tbn C)
find_package(tbn 0.1 CONFIG REQUIRED)
add_executable(use_tbn use_tbn.c)
target_link_libraries(use_tbn PRIVATE tbn::tbn)
target_compile_definitions(use_tbn PRIVATE TBN_PACKAGE_VERSION="${tbn_VERSION}")
