losae_test(NAME fleet_split_test SOURCES fleet_split_test.cc DEPS losae::fleet_split LABEL unit)
losae_test(NAME fleet_search_test SOURCES fleet_search_test.cc DEPS losae::fleet_core LABEL unit)
losae_test(NAME fleet_service_test SOURCES fleet_service_test.cc DEPS losae::fleet_service
           LABEL integration)
losae_test(NAME grpc_orchestrator_test SOURCES grpc_orchestrator_test.cc
           DEPS losae::fleet_core gRPC::grpc++ LABEL integration)
