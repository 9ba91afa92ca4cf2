# amsys-security: the DDS Security keystore from deploy/security/policy.yaml (docs/security.md).
add_executable(amsys-security amsys_security.cpp)
target_compile_options(amsys-security PRIVATE ${AMSYS_WARNINGS})
target_link_libraries(amsys-security PRIVATE amsys_transport amsys_util OpenSSL::Crypto)
