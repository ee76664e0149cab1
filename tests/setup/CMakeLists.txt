# The fresh-machine check: system paths the code reads come from packages setup.sh installs.
add_test(NAME SetupInstallsEverySystemPathTheCodeReads
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_system_paths.sh" "${MASA_SOURCE_DIR}")
set_tests_properties(SetupInstallsEverySystemPathTheCodeReads PROPERTIES LABELS unit TIMEOUT 60)
# The check itself can fail: a tree whose code names the en language link (which only the
# recommended package asterisk-core-sounds-en creates) and a path no package owns.
set(bad_tree "${CMAKE_CURRENT_BINARY_DIR}/bad_tree")
file(MAKE_DIRECTORY "${bad_tree}/scripts" "${bad_tree}/tests" "${bad_tree}/libs")
file(COPY "${MASA_SOURCE_DIR}/scripts/setup.sh" DESTINATION "${bad_tree}/scripts")
file(WRITE "${bad_tree}/tests/bad.cpp" "const char* a = \"/usr/share/asterisk/sounds/en/hello-world.g722\";\n")
file(WRITE "${bad_tree}/libs/bad.cpp" "const char* b = \"/etc/hostname\";\n")
add_test(NAME SetupPathCheckRefusesALanguageLinkAndAnUnownedPath
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/check_system_paths.sh" "${bad_tree}")
set_tests_properties(SetupPathCheckRefusesALanguageLinkAndAnUnownedPath PROPERTIES LABELS unit TIMEOUT 60
  PASS_REGULAR_EXPRESSION "UNOWNED  /etc/hostname.*MISSING  /usr/share/asterisk/sounds/en/hello-world.g722")

# Citations resolve inside the repository: no reference to the shared design notes kept beside
# it, and every `docs/FILE.md §N` / `docs/decisions.md Dn` names an existing heading.
add_test(NAME DocsCiteOnlyTheRepository COMMAND bash "${MASA_SOURCE_DIR}/scripts/check_doc_references.sh" "${MASA_SOURCE_DIR}")
set_tests_properties(DocsCiteOnlyTheRepository PROPERTIES LABELS unit TIMEOUT 60)

# cmake --install into a temporary prefix, then `masa demo` from there.
add_test(NAME InstalledMasaRunsTheDemoFromItsPrefix
         COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/install_test.sh" "${CMAKE_BINARY_DIR}")
set_tests_properties(InstalledMasaRunsTheDemoFromItsPrefix PROPERTIES LABELS integration TIMEOUT 300)

# One FFT: FFTW is planned only in libs/dsp (RealFft); the check fails on a tree that plans elsewhere.
add_test(NAME FftwIsPlannedOnlyInLibsDsp COMMAND bash "${MASA_SOURCE_DIR}/scripts/check_fftw_plans.sh" "${MASA_SOURCE_DIR}")
set_tests_properties(FftwIsPlannedOnlyInLibsDsp PROPERTIES LABELS unit TIMEOUT 60)
set(fftw_tree "${CMAKE_CURRENT_BINARY_DIR}/fftw_tree")
file(MAKE_DIRECTORY "${fftw_tree}/libs/dsp" "${fftw_tree}/libs/other")
file(WRITE "${fftw_tree}/libs/dsp/ok.cpp" "void* p = fftwf_plan_dft_r2c_1d(8, 0, 0, 0);\n")
file(WRITE "${fftw_tree}/libs/other/bad.cpp" "void* q = fftw_plan_dft_c2r_1d(8, 0, 0, 0);\n")
add_test(NAME FftwPlanCheckRefusesAPlanOutsideLibsDsp COMMAND bash "${MASA_SOURCE_DIR}/scripts/check_fftw_plans.sh" "${fftw_tree}")
set_tests_properties(FftwPlanCheckRefusesAPlanOutsideLibsDsp PROPERTIES LABELS unit TIMEOUT 60
  PASS_REGULAR_EXPRESSION "libs/other/bad.cpp:1:" FAIL_REGULAR_EXPRESSION "ok.cpp")

# Agents unaware of hosting: no threads, locks, live host or libjack in agents/; the check fails on a tree that has them.
add_test(NAME AgentsDoNotKnowHowTheyAreHosted COMMAND bash "${MASA_SOURCE_DIR}/scripts/check_agent_hosting.sh" "${MASA_SOURCE_DIR}")
set_tests_properties(AgentsDoNotKnowHowTheyAreHosted PROPERTIES LABELS unit TIMEOUT 60)
set(hosting_tree "${CMAKE_CURRENT_BINARY_DIR}/hosting_tree")
file(MAKE_DIRECTORY "${hosting_tree}/agents/ok" "${hosting_tree}/agents/bad")
file(WRITE "${hosting_tree}/agents/ok/ok.cpp" "#include <vector>\n")
file(WRITE "${hosting_tree}/agents/bad/bad.cpp" "#include <vector>\n#include <thread>\n")
add_test(NAME AgentHostingCheckRefusesAThreadInAnAgent COMMAND bash "${MASA_SOURCE_DIR}/scripts/check_agent_hosting.sh" "${hosting_tree}")
set_tests_properties(AgentHostingCheckRefusesAThreadInAnAgent PROPERTIES LABELS unit TIMEOUT 60
  PASS_REGULAR_EXPRESSION "agents/bad/bad.cpp:2:" FAIL_REGULAR_EXPRESSION "ok.cpp")
