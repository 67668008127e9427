#version 450 core
uint hasVersion() { return 1u; }
