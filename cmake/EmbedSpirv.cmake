# Script mode: turn one .spv file into a C++ definition of a named gpu::ShaderCode.
file(READ ${SPV} hex HEX)
string(LENGTH "${hex}" nchars)
set(body "")
set(i 0)
while(i LESS nchars)
  # SPIR-V words are little-endian in the file.
  string(SUBSTRING "${hex}" ${i} 8 w)
  string(SUBSTRING "${w}" 0 2 b0)
  string(SUBSTRING "${w}" 2 2 b1)
  string(SUBSTRING "${w}" 4 2 b2)
  string(SUBSTRING "${w}" 6 2 b3)
  string(APPEND body "0x${b3}${b2}${b1}${b0}u,")
  math(EXPR i "${i} + 8")
  math(EXPR col "${i} % 96")
  if(col EQUAL 0)
    string(APPEND body "\n")
  endif()
endwhile()
file(WRITE ${OUT} "// Generated from ${NAME}. Do not edit.
#include \"${HEADER}\"
namespace ${NAMESPACE} {
namespace {
const uint32_t kWords[] = {
${body}};
}  // namespace
const gpu::ShaderCode ${IDENT}{\"${NAME}\", kWords};
}  // namespace ${NAMESPACE}
")
