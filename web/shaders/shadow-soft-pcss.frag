#version 300 es
precision highp float;
// softness=pcss: shadow-soft.glsl compiled for this mode alone.

#define SOFTNESS PCSS
// #include "shadow-soft.glsl"
