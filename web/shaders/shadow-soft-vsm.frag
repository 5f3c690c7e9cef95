#version 300 es
precision highp float;
// softness=vsm: shadow-soft.glsl compiled for this mode alone.

#define SOFTNESS VSM
// #include "shadow-soft.glsl"
