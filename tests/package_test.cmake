# ctest (issue 16 item 3): the Debian package. `cpack -G DEB` in the build tree, then its control
# data and contents are checked, it is unpacked into a temporary root and the unpacked programs run:
# footfall-launch --help, and a dry run of the installed local deployment, which finds the programs
# beside the installed launcher. Arguments: -DBUILD_DIR=<footfall build tree>.
set(work "${BUILD_DIR}/package-test")
file(REMOVE_RECURSE "${work}")
file(MAKE_DIRECTORY "${work}")
include(${CMAKE_CURRENT_LIST_DIR}/script_run.cmake)
function(expect text pattern what)
  if(NOT text MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: no match for '${pattern}' in:\n${text}")
  endif()
endfunction()

run(cpack -G DEB --config "${BUILD_DIR}/CPackConfig.cmake" -B "${work}")
file(GLOB debs "${work}/footfall_*.deb")
list(LENGTH debs count)
if(NOT count EQUAL 1)
  message(FATAL_ERROR "expected one footfall_*.deb in ${work}, found: ${debs}")
endif()

run(dpkg-deb --field "${debs}" Package Version Architecture Depends)
expect("${last_output}" "Package: footfall" "control")
expect("${last_output}" "Depends:[^\n]*libfastrtps2\\.9" "control: the Fast DDS library")
expect("${last_output}" "Depends:[^\n]*fastdds-tools" "control: the fastdds tool")

run(dpkg-deb --info "${debs}" conffiles)
expect("${last_output}" "/etc/footfall/footfall.env" "conffiles")

run(dpkg-deb --contents "${debs}")
foreach(path
    ./usr/bin/footfall-launch ./usr/bin/footfall-gateway ./usr/bin/footfall-planner ./usr/bin/footfall-warmstart
    ./usr/bin/footfall ./usr/share/footfall/profiles/local.xml ./usr/share/footfall/profiles/lan.xml
    ./usr/share/footfall/profiles/discovery-server.xml ./usr/share/footfall/deployments/local.yaml
    ./usr/share/footfall/deployments/planner-host.yaml ./usr/lib/systemd/system/footfall-planner@.service
    ./usr/lib/systemd/system/footfall-gateway.service ./usr/lib/systemd/system/footfall-launch.service
    ./etc/footfall/footfall.env)
  string(REPLACE "." "\\." pattern "${path}")
  expect("${last_output}" " ${pattern}\n" "package contents")
endforeach()

set(root "${work}/root")
run(dpkg-deb -x "${debs}" "${root}")
file(READ "${root}/usr/lib/systemd/system/footfall-planner@.service" unit)
expect("${unit}" "ExecStart=/usr/bin/footfall-planner " "footfall-planner@.service")
run("${root}/usr/bin/footfall-launch" --help)
expect("${last_output}" "deployment file" "footfall-launch --help")
run(env -u FOOTFALL_PLANNERS PATH=/nonexistent "${root}/usr/bin/footfall-launch" --dry-run
    "${root}/usr/share/footfall/deployments/local.yaml")
expect("${last_output}" "gateway: ${root}/usr/bin/footfall-gateway --state-dir" "the installed launcher's dry run")
expect("${last_output}" "planner-1: ${root}/usr/bin/footfall-planner --id" "the installed launcher's dry run")
message(STATUS "${last_output}")
