find_package(Catch2 2 REQUIRED)
file(GLOB SCREE_TEST_SRC CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(scree_tests main.cpp ${SCREE_TEST_SRC})
target_link_libraries(scree_tests PRIVATE scree_lua Catch2::Catch2)
target_compile_options(scree_tests PRIVATE ${SCREE_WARN})
target_compile_definitions(scree_tests PRIVATE
  SCREE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SCREE_BINARY="$<TARGET_FILE:scree>")

# one ctest entry per Catch2 tag, labelled the same, so `ctest -L physics` works
foreach(tag core physics io lua repl determinism scenario bodies geometry render bonds dragline rig robustness sandbox extremes)
  add_test(NAME ${tag} COMMAND scree_tests "[${tag}]" --order decl)
  set_tests_properties(${tag} PROPERTIES LABELS ${tag} ENVIRONMENT "OMP_NUM_THREADS=2"
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# the reference values in tests/data must match what tools/reference_values.py computes
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reference_data COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/reference_values.py --check)
  set_tests_properties(reference_data PROPERTIES LABELS physics)
endif()

# every C++ source as the root .clang-format has it (tools/check_format.sh --fix reformats)
add_test(NAME format COMMAND ${PROJECT_SOURCE_DIR}/tools/check_format.sh)
set_tests_properties(format PROPERTIES LABELS core)

# ParaView opens a run: its XDMF sidecar read by pvpython (Debian's python3-paraview, which
# tools/setup.sh installs), and the h5py recipe of docs/hdf5.md run as written (python3-h5py)
find_program(SCREE_PVPYTHON pvpython)
find_program(SCREE_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(SCREE_PVPYTHON)
  add_test(NAME paraview COMMAND ${SCREE_PVPYTHON} --force-offscreen-rendering ${CMAKE_CURRENT_SOURCE_DIR}/io/paraview_check.py
                                 --scree $<TARGET_FILE:scree>)
else()
  add_test(NAME paraview COMMAND sh -c "echo 'pvpython not found: tools/setup.sh installs python3-paraview'; exit 1")
endif()
add_test(NAME hdf5_recipe COMMAND ${SCREE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/io/hdf5_recipe.py --scree $<TARGET_FILE:scree>
                                  --source ${PROJECT_SOURCE_DIR})
set_tests_properties(paraview hdf5_recipe PROPERTIES LABELS io ENVIRONMENT "OMP_NUM_THREADS=2;MPLBACKEND=Agg")

# the teaching track (docs/tutorial/): every lesson runs as a student runs it, one entry each; the
# script checks what its page says the student should see and fails with a message when it does not
file(GLOB SCREE_LESSONS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/tutorial/[0-9][0-9]_*.lua)
foreach(lesson ${SCREE_LESSONS})
  get_filename_component(name ${lesson} NAME_WE)
  add_test(NAME tutorial_${name} COMMAND $<TARGET_FILE:scree> run ${lesson} --quiet --out ${CMAKE_CURRENT_BINARY_DIR}/tutorial/${name})
  set_tests_properties(tutorial_${name} PROPERTIES LABELS tutorial ENVIRONMENT "OMP_NUM_THREADS=2" TIMEOUT 300
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()

# the study driver's job lists run by GNU parallel (two tiny runs on one bed, two at once); the
# folder is emptied first, since a finished run is skipped on a rerun
set(SCREE_STUDY_CHECK ${CMAKE_CURRENT_BINARY_DIR}/study_check)
add_test(NAME study_parallel COMMAND sh -c "rm -rf '${SCREE_STUDY_CHECK}' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=tiny --set matrix=check --set seeds=1 --set runner=parallel --set jobs=2 --out '${SCREE_STUDY_CHECK}' && grep -q '| 0.1 m/s | 1 |' '${SCREE_STUDY_CHECK}/study.md' && grep -q '| 0.2 m/s | 1 |' '${SCREE_STUDY_CHECK}/study.md' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=tiny --set matrix=check --set seeds=1 --set runner=status --out '${SCREE_STUDY_CHECK}' | grep -q 'runs 2 done, 0 stopped midway (they resume), 0 to run, of 2'")
set_tests_properties(study_parallel PROPERTIES LABELS study TIMEOUT 900)
# the job lists alone: a bed is poured for the cases' own drag distance (its length follows it),
# so every bed line carries the distance the case lines do, and the cases find their beds; the
# schemes with the same rock (local damping 0.05 and 0.15) share one bed, so no bed is local05's
set(SCREE_STUDY_LIST ${CMAKE_CURRENT_BINARY_DIR}/study_list)
add_test(NAME study_jobs COMMAND sh -c "rm -rf '${SCREE_STUDY_LIST}' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=small --set seeds=2 --set distance=3 --set runner=list --out '${SCREE_STUDY_LIST}' && test $(grep -c . '${SCREE_STUDY_LIST}/jobs_beds.txt') -gt 0 && test $(grep -c -- '--set distance=3 --set pour_only=1' '${SCREE_STUDY_LIST}/jobs_beds.txt') -eq $(grep -c . '${SCREE_STUDY_LIST}/jobs_beds.txt') && ! grep -q bed_local05 '${SCREE_STUDY_LIST}/jobs_beds.txt' && grep -q bed_viscous_i1.44_s2 '${SCREE_STUDY_LIST}/jobs_beds.txt' && grep -q bed_local15_i1.44_s2 '${SCREE_STUDY_LIST}/jobs_beds.txt'")
set_tests_properties(study_jobs PROPERTIES LABELS study TIMEOUT 60)
# a bed stopped midway in its pour (a resume state as dragline.lua writes it) is reported as such
set(SCREE_STUDY_POURING ${CMAKE_CURRENT_BINARY_DIR}/study_pouring)
add_test(NAME study_status_pouring COMMAND sh -c "rm -rf '${SCREE_STUDY_POURING}' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=tiny --set matrix=check --set seeds=1 --set runner=list --out '${SCREE_STUDY_POURING}' > /dev/null && mkdir -p '${SCREE_STUDY_POURING}/beds/bed_local15_i1.44_s1' && printf 'return {[\"pour\"]=\"bed\",\\n[\"sittings\"]=3,\\n[\"step\"]=10}\\n' > '${SCREE_STUDY_POURING}/beds/bed_local15_i1.44_s1/bed_resume.lua' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=tiny --set matrix=check --set seeds=1 --set runner=status --out '${SCREE_STUDY_POURING}' > '${SCREE_STUDY_POURING}/status.txt' && grep -q 'beds 0 of 1 poured, 1 stopped midway (they resume)' '${SCREE_STUDY_POURING}/status.txt' && grep -q 'pouring  bed_local15_i1.44_s1: stopped in the bed, 3 sitting(s) so far' '${SCREE_STUDY_POURING}/status.txt'")
set_tests_properties(study_status_pouring PROPERTIES LABELS study TIMEOUT 60)
# the thesis's full-size runs: 2 s of drag each (a time, not a distance), from a chosen first seed;
# time and distance together are refused
set(SCREE_STUDY_TIME ${CMAKE_CURRENT_BINARY_DIR}/study_time)
add_test(NAME study_jobs_time COMMAND sh -c "rm -rf '${SCREE_STUDY_TIME}' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=full --set seeds=2 --set first_seed=7 --set time=2 --set only=inclination --set runner=list --out '${SCREE_STUDY_TIME}' && test $(grep -c . '${SCREE_STUDY_TIME}/jobs_cases.txt') -eq 6 && test $(grep -c -- '--set seed=7 .*--set time=2 --out' '${SCREE_STUDY_TIME}/jobs_cases.txt') -eq 3 && test $(grep -c -- '--set seed=8 .*--set time=2 --out' '${SCREE_STUDY_TIME}/jobs_cases.txt') -eq 3 && ! grep -q -- '--set distance' '${SCREE_STUDY_TIME}/jobs_cases.txt' '${SCREE_STUDY_TIME}/jobs_beds.txt' && grep -q 'i1.44_v0.2_viscous_s7/done' '${SCREE_STUDY_TIME}/jobs_cases.txt' && grep -q 'bed_viscous_i25_s8' '${SCREE_STUDY_TIME}/jobs_beds.txt' && ! grep -q '_s1/' '${SCREE_STUDY_TIME}/jobs_cases.txt' && { if '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set time=2 --set distance=3 --set runner=list --out '${SCREE_STUDY_TIME}' > '${SCREE_STUDY_TIME}/both.txt' 2>&1; then exit 1; fi; } && grep -q 'dragline_study.lua:[0-9]*: --set time=2: give time or distance, not both' '${SCREE_STUDY_TIME}/both.txt'")
set_tests_properties(study_jobs_time PROPERTIES LABELS study TIMEOUT 60)
# the merge's table along the drag: made-up runs with known numbers (tests/data/study_merge): at each
# half bucket length, the mean and sample standard deviation of the finished seeds that got there; a
# seed that stopped short counts only where it got (n), a run without `done` nowhere
set(SCREE_STUDY_MERGE ${CMAKE_CURRENT_BINARY_DIR}/study_merge)
add_test(NAME study_merge COMMAND sh -c "rm -rf '${SCREE_STUDY_MERGE}' && cp -r '${PROJECT_SOURCE_DIR}/tests/data/study_merge' '${SCREE_STUDY_MERGE}' && '$<TARGET_FILE:scree>' run '${PROJECT_SOURCE_DIR}/scenarios/dragline_study.lua' --quiet --set size=small --set seeds=2 --set only=speed --set runner=merge --out '${SCREE_STUDY_MERGE}' && grep -qF '| 0.1 m/s | 2 | engaged, engaged | 3.00 ± 1.41 |' '${SCREE_STUDY_MERGE}/study.md' && grep -qF '| 0.16 m/s | 0 | pending |' '${SCREE_STUDY_MERGE}/study.md' && grep -qF '| case | 0.5 | 1 |' '${SCREE_STUDY_MERGE}/study.md' && grep -qF '| 0.1 m/s | 1.50 ± 0.71 / 20 ± 14 | 3.00 ± 1.41 / 40 ± 28 |' '${SCREE_STUDY_MERGE}/study.md' && grep -qF '| 0.16 m/s | - | - |' '${SCREE_STUDY_MERGE}/study.md' && grep -qF '| 0.2 m/s | 2.00 ± 0.71 / 12 ± 1 | 3.00 / 33 (n 1) |' '${SCREE_STUDY_MERGE}/study.md'")
set_tests_properties(study_merge PROPERTIES LABELS study TIMEOUT 60)

# the calibration lab (scenarios/lab/, docs/calibration.md): each test at size tiny as a user runs
# it; the script's physics checks fail it with a message. The calibration reaches a bulk density
# it was not written for (its default target is 800 kg/m^3). `ctest -L lab` runs them.
# entries: name|script|extra arguments separated by commas
set(SCREE_LAB_RUNS
    "density|density"
    "density_spheres|density|--set,particles=spheres"
    "compression|compression"
    "repose_funnel|repose|--set,method=funnel"
    "repose_wall|repose|--set,method=wall"
    "calibrate|calibrate|--set,test=density,--set,target=700")
foreach(entry ${SCREE_LAB_RUNS})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 script)
  list(LENGTH parts n)
  set(extra "")
  if(n GREATER 2)
    list(GET parts 2 extra)
    string(REPLACE "," ";" extra "${extra}")
  endif()
  add_test(NAME lab_${name} COMMAND $<TARGET_FILE:scree> run ${PROJECT_SOURCE_DIR}/scenarios/lab/${script}.lua --quiet
                                    --out ${CMAKE_CURRENT_BINARY_DIR}/lab/${name} --set size=tiny ${extra})
  set_tests_properties(lab_${name} PROPERTIES LABELS lab ENVIRONMENT "OMP_NUM_THREADS=2" TIMEOUT 400
                       WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endforeach()
