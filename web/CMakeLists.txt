# The page of rig demo: web/src bundled with three.js (web/node_modules, from
# npm by scripts/setup) by Debian's esbuild into one script, which app/ links
# into the rig binary with the page template (app/demo_assets.S).
find_program(ESBUILD esbuild)
set(RIG_DEMO_BUNDLE ${CMAKE_CURRENT_BINARY_DIR}/demo_bundle.js PARENT_SCOPE)
set(RIG_DEMO_TEMPLATE ${CMAKE_CURRENT_SOURCE_DIR}/demo.html PARENT_SCOPE)
set(bundle ${CMAKE_CURRENT_BINARY_DIR}/demo_bundle.js)
if(ESBUILD AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three/package.json)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.js)
  add_custom_command(
    OUTPUT ${bundle}
    COMMAND ${ESBUILD} ${CMAKE_CURRENT_SOURCE_DIR}/src/demo.js --bundle --minify --format=iife --target=es2020
            --legal-comments=eof --log-level=warning --outfile=${bundle}
    DEPENDS ${sources} ${CMAKE_CURRENT_SOURCE_DIR}/node_modules/three/package.json
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "Bundling the rig demo page (esbuild, three.js)")
  add_custom_target(demo_bundle DEPENDS ${bundle})
  set(RIG_DEMO_BUILT ON PARENT_SCOPE)
else()
  message(WARNING "rig demo: esbuild or web/node_modules/three is missing (run scripts/setup); "
                  "rig demo will say that this build has no page")
  file(WRITE ${bundle} "")
  add_custom_target(demo_bundle)
endif()
