#pragma once
// The OpenGL 4.5 core API (prototypes only). Which library provides the entry points is the
// context's business (gl_context.cpp); the passes see plain GL.
#ifndef GL_GLEXT_PROTOTYPES
#define GL_GLEXT_PROTOTYPES 1
#endif
#include <GL/glcorearb.h>
