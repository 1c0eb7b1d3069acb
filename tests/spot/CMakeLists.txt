losae_test(NAME spot_proto_facts_test SOURCES spot_proto_facts_test.cc LABEL unit
           DEPS losae::proto protobuf::libprotobuf nlohmann_json::nlohmann_json)
losae_test(NAME spot_wire_compat_test SOURCES wire_compat_test.cc LABEL unit
           DEPS losae::proto protobuf::libprotobuf)
