# plm_analysis: aggregation of session databases, the difference matrix and its
# analysis (triangle inequality, PCA, k-means, reliability, MDS), figures and
# reports. Every .cpp here but main.cpp is the library; main.cpp is plm-analyze.
file(GLOB PLM_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM PLM_ANALYSIS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)

add_library(plm_analysis ${PLM_ANALYSIS_SOURCES})
target_include_directories(plm_analysis PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>)
target_link_libraries(plm_analysis
  PUBLIC plm_schema plm_stimuli plm_plot Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE plm_version Threads::Threads)

add_executable(plm-analyze main.cpp)
target_link_libraries(plm-analyze PRIVATE plm_analysis plm_version CLI11::CLI11)
