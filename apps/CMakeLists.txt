file(GLOB _app_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(contessa ${_app_sources})
target_link_libraries(contessa PRIVATE contessa::recon nlohmann_json::nlohmann_json)
contessa_setup_target(contessa)
