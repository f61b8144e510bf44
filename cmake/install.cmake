# `cmake --install <build> --prefix P`: the SDK. P/bin holds kage and kage-view, P/lib libkage and
# libkage_testing, P/include/kage the public headers, P/share/kage/nodes the shadow group library,
# and P/lib/cmake/kage the package (find_package(kage 0.1) gives kage::kage and kage::testing).
include(CMakePackageConfigHelpers)

foreach(header ${KAGE_PUBLIC_HEADERS})
  get_filename_component(dir ${header} DIRECTORY)
  install(FILES ${header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kage/${dir})
endforeach()
# A plugin's one include: <kage/plugin.h>.
install(FILES graph/plugin.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/kage)

install(TARGETS kage_engine kage_testing EXPORT kageTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS kage kage-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES nodes/shadow.kage DESTINATION ${CMAKE_INSTALL_DATADIR}/kage/nodes)

set(KAGE_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kage)
install(EXPORT kageTargets NAMESPACE kage:: DESTINATION ${KAGE_CMAKE_DIR})
configure_package_config_file(cmake/kageConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/kageConfig.cmake
  INSTALL_DESTINATION ${KAGE_CMAKE_DIR})
# 0.x: a minor version may change the API, so find_package(kage 0.1) accepts 0.1.* only.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kageConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kageConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kageConfigVersion.cmake
  DESTINATION ${KAGE_CMAKE_DIR})
