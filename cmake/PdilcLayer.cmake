# pdilc_layer(NAME DIR [PUBLIC deps...] [PRIVATE deps...])
#
# One layer of pdilc: the static library pdilc_NAME (alias pdilc::NAME) built from DIR/*.cpp,
# whose headers DIR/*.hpp are included as <pdilc/NAME/file.hpp> (DIR/detail/*.hpp are private to
# the layer's sources: visible in the build tree, never installed). The layer's include directory
# in the build tree holds a single symbolic link, build/include/NAME/pdilc/NAME -> DIR, so a
# target sees exactly the layers it links (PUBLIC dependencies pass their headers on, PRIVATE
# ones do not). `cmake --install` puts the headers in include/pdilc/NAME/ and the library in the
# export set pdilcTargets (pdilc::NAME for a find_package(pdilc) consumer).
include(GNUInstallDirs)

function(pdilc_layer name dir)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "" "PUBLIC;PRIVATE")
  set(src_dir ${CMAKE_SOURCE_DIR}/${dir})
  set(include_root ${CMAKE_BINARY_DIR}/include/${name})
  file(MAKE_DIRECTORY ${include_root}/pdilc)
  if(NOT EXISTS ${include_root}/pdilc/${name})
    file(CREATE_LINK ${src_dir} ${include_root}/pdilc/${name} SYMBOLIC)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${src_dir}/*.cpp)
  file(GLOB headers CONFIGURE_DEPENDS ${src_dir}/*.hpp)
  add_library(pdilc_${name} STATIC ${sources})
  add_library(pdilc::${name} ALIAS pdilc_${name})
  set_target_properties(pdilc_${name} PROPERTIES EXPORT_NAME ${name})
  target_compile_features(pdilc_${name} PUBLIC cxx_std_17)
  target_compile_options(pdilc_${name} PRIVATE -Wall -Wextra)
  target_include_directories(pdilc_${name} PUBLIC $<BUILD_INTERFACE:${include_root}>
                                                  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(pdilc_${name} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  install(TARGETS pdilc_${name} EXPORT pdilcTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pdilc/${name})
endfunction()
