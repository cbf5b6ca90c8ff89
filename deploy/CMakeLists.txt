# Deployment (docs/deployment.md): the programs in bin/, the profiles, the deployment files and the
# systemd units in their FHS places (GNUInstallDirs), and a Debian package of it all (CPack DEB).
#
# The build tree gets the same layout for its programs: <build>/bin holds footfall-launch and a link
# to every other program, so that footfall-launch finds them beside itself there as when installed.

set(footfall_programs footfall-solve footfall-verify footfall-planner footfall-warmstart footfall-library
    footfall-gateway footfall footfall-follow footfall-launch footfall-discovery)
if(TARGET footfall-record)  # issue 15's recorder, where it is built
  list(APPEND footfall_programs footfall-record)
endif()
if(TARGET footfall-replay)
  list(APPEND footfall_programs footfall-replay)
endif()

set_target_properties(footfall-launch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
foreach(program IN LISTS footfall_programs)
  if(NOT program STREQUAL "footfall-launch")
    get_target_property(program_dir ${program} BINARY_DIR)
    file(CREATE_LINK ${program_dir}/${program} ${PROJECT_BINARY_DIR}/bin/${program} SYMBOLIC)
  endif()
endforeach()

install(TARGETS ${footfall_programs} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES profiles/local.xml profiles/lan.xml profiles/discovery-server.xml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/footfall/profiles)
install(FILES local.yaml hosts/gateway-host.yaml hosts/planner-host.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/footfall/deployments)
install(FILES ../examples/ball_throw.yaml ../examples/hopper_hop_towr.yaml ../examples/hopper_block_towr.yaml
              ../examples/hopper_hop_phases.yaml ../examples/biped_walk.yaml
              ../examples/biped_walk_phases.yaml ../examples/biped_run_phases.yaml
        DESTINATION ${CMAKE_INSTALL_DATADIR}/footfall/examples)
install(PROGRAMS security/make_test_pki.sh DESTINATION ${CMAKE_INSTALL_DATADIR}/footfall/security)
install(FILES security/governance.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/footfall/security)

# systemd units and their environment file, written at install time for the prefix installed to
# (cmake --install --prefix P, or CPack's /usr): programs in P/bin, data in P/share, configuration in
# /etc for the prefix /usr (as GNUInstallDirs has it), else in P/etc.
install(CODE "
  set(prefix \"\${CMAKE_INSTALL_PREFIX}\")
  set(CMAKE_INSTALL_FULL_BINDIR \"\${prefix}/${CMAKE_INSTALL_BINDIR}\")
  set(CMAKE_INSTALL_FULL_DATADIR \"\${prefix}/${CMAKE_INSTALL_DATADIR}\")
  if(prefix STREQUAL \"/usr\")
    set(CMAKE_INSTALL_FULL_SYSCONFDIR /etc)
  else()
    set(CMAKE_INSTALL_FULL_SYSCONFDIR \"\${prefix}/etc\")
  endif()
  foreach(unit footfall-gateway.service footfall-warmstart.service footfall-planner@.service
          footfall-launch.service footfall.target)
    configure_file(\"${CMAKE_CURRENT_SOURCE_DIR}/systemd/\${unit}.in\"
                   \"\$ENV{DESTDIR}\${prefix}/lib/systemd/system/\${unit}\" @ONLY)
  endforeach()
  file(INSTALL \"${CMAKE_CURRENT_SOURCE_DIR}/systemd/footfall.env\"
       DESTINATION \"\${CMAKE_INSTALL_FULL_SYSCONFDIR}/footfall\")  # (file(INSTALL) adds DESTDIR itself)
  message(STATUS \"Installing: systemd units in \$ENV{DESTDIR}\${prefix}/lib/systemd/system, \"
                 \"footfall.env in \$ENV{DESTDIR}\${CMAKE_INSTALL_FULL_SYSCONFDIR}/footfall\")
")

# `cpack -G DEB` in the build tree: footfall_<version>_<arch>.deb for Debian 12.
set(CPACK_PACKAGE_NAME footfall)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Footfall maintainers <footfall@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Contact-implicit trajectory optimization for legged robots, as DDS services")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)  # installs to /usr under DESTDIR: /etc lands in the package, not on this machine
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)  # dpkg-shlibdeps: the Debian libraries the programs link
set(CPACK_DEBIAN_PACKAGE_DEPENDS "fastdds-tools")  # `fastdds discovery`, `fastdds shm clean`
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA ${CMAKE_CURRENT_SOURCE_DIR}/debian/postinst
    ${CMAKE_CURRENT_SOURCE_DIR}/debian/conffiles)  # footfall.env: kept when the package is removed
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
