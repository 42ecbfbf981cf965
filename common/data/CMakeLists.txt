# Datasets: the sample type and (coming) the WayFAST-format reader and writer.
add_library(fedec_data INTERFACE)
target_include_directories(fedec_data INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(fedec_data INTERFACE fedec::base ${OpenCV_LIBS})
add_library(fedec::data ALIAS fedec_data)
