# cemsac_require_target(TARGET USER PROVIDER): stop the configure step with a message that says
# how to fix it when a target another package of this workspace defines is missing. The packages
# link each other's targets by name (so that a target brings only its own include directory), and
# those exist only when the packages are configured in one catkin_make workspace.
function(cemsac_require_target target user provider)
  if(NOT TARGET ${target})
    message(FATAL_ERROR "${user} needs ${provider}'s ${target} target: build the packages in one catkin_make "
                        "workspace (src/${provider} beside src/${PROJECT_NAME})")
  endif()
endfunction()
