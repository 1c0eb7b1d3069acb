# Helpers shared by every CMakeLists of the project.

# Warnings for project code only; generated proto code is compiled without them.
function(losae_project_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wno-unused-parameter)
  if(LOSAE_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# losae_library(NAME name SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Defines losae_<name> with alias losae::<name>; headers are included by full path from the root.
function(losae_library)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(losae_${ARG_NAME} ${ARG_SOURCES})
  add_library(losae::${ARG_NAME} ALIAS losae_${ARG_NAME})
  target_include_directories(losae_${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(losae_${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  losae_project_warnings(losae_${ARG_NAME})
endfunction()

# losae_executable(NAME name SOURCES ... [DEPS ...] [INSTALL])
# INSTALL: `cmake --install` puts it in the prefix's bin/ (the services, the CLI, the harness),
# each its own component (`cmake --install build --component losae` installs the CLI alone).
include(GNUInstallDirs)
function(losae_executable)
  cmake_parse_arguments(ARG "INSTALL" "NAME" "SOURCES;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_include_directories(${ARG_NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  losae_project_warnings(${ARG_NAME})
  if(ARG_INSTALL)
    install(TARGETS ${ARG_NAME} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT ${ARG_NAME})
  endif()
endfunction()

# losae_test(NAME name SOURCES ... DEPS ... LABEL unit|integration|e2e [TIMEOUT s])
function(losae_test)
  cmake_parse_arguments(ARG "" "NAME;LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_LABEL MATCHES "^(unit|integration|e2e)$")
    message(FATAL_ERROR "losae_test(${ARG_NAME}): LABEL must be unit, integration or e2e")
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  losae_executable(NAME ${ARG_NAME} SOURCES ${ARG_SOURCES}
                   DEPS ${ARG_DEPS} GTest::gmock GTest::gtest_main)
  target_compile_definitions(${ARG_NAME} PRIVATE LOSAE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             LOSAE_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  set_tests_properties(${ARG_NAME} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
endfunction()

# Generated proto code goes to one tree, included as a system directory (no warnings from it).
set(LOSAE_PROTO_OUT "${PROJECT_BINARY_DIR}/proto/gen")
file(MAKE_DIRECTORY "${LOSAE_PROTO_OUT}")
find_program(LOSAE_GRPC_CPP_PLUGIN grpc_cpp_plugin REQUIRED)
set(LOSAE_GRPC_PROTO_DIR "/usr/share/grpc-proto" CACHE PATH "Directory of Debian's grpc-proto package")

# losae_generate_protos(OUT_SRCS var ROOT dir FILES paths/relative/to/ROOT.proto ...)
# Imports resolve against ROOT, the project's proto/ and grpc-proto.
function(losae_generate_protos)
  cmake_parse_arguments(ARG "" "OUT_SRCS;ROOT" "FILES" ${ARGN})
  set(srcs)
  foreach(rel ${ARG_FILES})
    string(REGEX REPLACE "\\.proto$" "" stem "${rel}")
    set(outs "${LOSAE_PROTO_OUT}/${stem}.pb.cc" "${LOSAE_PROTO_OUT}/${stem}.pb.h"
             "${LOSAE_PROTO_OUT}/${stem}.grpc.pb.cc" "${LOSAE_PROTO_OUT}/${stem}.grpc.pb.h")
    set(paths --proto_path=${ARG_ROOT})
    foreach(dir "${PROJECT_SOURCE_DIR}/proto" "${LOSAE_GRPC_PROTO_DIR}" ${Protobuf_INCLUDE_DIRS})
      if(NOT dir STREQUAL ARG_ROOT)
        list(APPEND paths --proto_path=${dir})
      endif()
    endforeach()
    add_custom_command(
      OUTPUT ${outs}
      COMMAND protobuf::protoc ${paths}
        --cpp_out=${LOSAE_PROTO_OUT} --grpc_out=${LOSAE_PROTO_OUT}
        --plugin=protoc-gen-grpc=${LOSAE_GRPC_CPP_PLUGIN}
        ${ARG_ROOT}/${rel}
      DEPENDS ${ARG_ROOT}/${rel} protobuf::protoc
      COMMENT "protoc ${rel}"
      VERBATIM)
    list(APPEND srcs "${LOSAE_PROTO_OUT}/${stem}.pb.cc" "${LOSAE_PROTO_OUT}/${stem}.grpc.pb.cc")
  endforeach()
  set(${ARG_OUT_SRCS} ${srcs} PARENT_SCOPE)
endfunction()
