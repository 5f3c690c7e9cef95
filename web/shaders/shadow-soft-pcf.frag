#version 300 es
precision highp float;
// softness=pcf's visibility, for view=error (the scene itself is shadow-lit.frag): shadow-soft.glsl compiled for this mode alone.

#define SOFTNESS PCF
// #include "shadow-soft.glsl"
