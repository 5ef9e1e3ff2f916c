# The many-clips recipe of docs/batch.md (tools/batch/) on two tiny synthetic clips.
add_test(NAME batch_recipe
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/batch_test.sh ${PROJECT_SOURCE_DIR}
                 $<TARGET_FILE_DIR:dvs_run>)
set_tests_properties(batch_recipe PROPERTIES LABELS batch TIMEOUT 180
                     ENVIRONMENT_MODIFICATION "DVS_WEIGHTS=unset:")
