file(GLOB FJR_CORE_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(fjr_core STATIC ${FJR_CORE_SRC})
target_include_directories(fjr_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
fjr_target_warnings(fjr_core)
