cmake_minimum_required(VERSION 3.10)
project(cemsac_msgs)

## Dependencies
find_package(catkin REQUIRED COMPONENTS message_generation std_msgs)

## Messages and services
add_message_files(FILES
  Action.msg
  EnvState.msg
  EpisodeSummary.msg
  Fitness.msg
  LearningCurve.msg
  Observation.msg
  RunConfig.msg
  RunEnd.msg
  TrainerStatus.msg
)
add_service_files(FILES
  Act.srv
  GetSpec.srv
  GetState.srv
  Reset.srv
  SetState.srv
  Step.srv
  StepBatch.srv
)
generate_messages(DEPENDENCIES std_msgs)

## Package
## The contract as a C++ interface for a client in the server's process (env_server_handle.h,
## header-only): the nodelet transport calls the server with the services' own types
catkin_package(INCLUDE_DIRS include CATKIN_DEPENDS message_runtime std_msgs)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
