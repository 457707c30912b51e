// contessa::gl — the renderer's one program, GLSL ES 3.00 (runs unchanged on GLES 3 and on
// desktop GL 4.3+ through ARB_ES3_compatibility, so both backends shade identically).
//
// uMode 0: Blinn-Phong with a directional key light (uLight, eye space, towards the light) and a
// weak diffuse fill light from the lower right, so faces turned away stay readable in print;
// the orthographic eye looks along -z, so the view vector is +z. Front faces take uColor,
// back faces (seen only on an open surface) uBackColor with the normal flipped. Normals arrive
// unnormalised (area-weighted sums, mesh_renderer.hpp) and are normalised here.
// uMode 1: flat uColor (wireframe, contours).
#pragma once

namespace contessa::gl::detail {

inline constexpr const char* kVertexShader = R"(#version 300 es
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
uniform mat4 uModelView;
uniform mat4 uProjection;
out vec3 vNormal;
void main() {
  vNormal = mat3(uModelView) * aNormal;
  gl_Position = uProjection * (uModelView * vec4(aPosition, 1.0));
}
)";

inline constexpr const char* kFragmentShader = R"(#version 300 es
precision highp float;
in vec3 vNormal;
uniform int uMode;
uniform vec3 uColor;
uniform vec3 uBackColor;
uniform vec3 uLight;
out vec4 fragColor;
void main() {
  if (uMode == 1) {
    fragColor = vec4(uColor, 1.0);
    return;
  }
  float len = length(vNormal);
  vec3 n = len > 0.0 ? vNormal / len : vec3(0.0, 0.0, 1.0);
  vec3 base = uColor;
  if (!gl_FrontFacing) {
    n = -n;
    base = uBackColor;
  }
  vec3 l = normalize(uLight);
  float diffuse = max(dot(n, l), 0.0);
  vec3 h = normalize(l + vec3(0.0, 0.0, 1.0));
  // Specular exponent 32 by five squarings: pow() is exp(log()) and costs a software
  // rasteriser (llvmpipe) more than the rest of the shader.
  float s = diffuse > 0.0 ? max(dot(n, h), 0.0) : 0.0;
  s *= s;
  s *= s;
  s *= s;
  s *= s;
  float specular = s * s;
  float fill = max(dot(n, normalize(vec3(0.45, -0.55, 0.7))), 0.0);
  vec3 c = base * (0.18 + 0.72 * diffuse + 0.22 * fill) + vec3(0.22 * specular);
  fragColor = vec4(min(c, vec3(1.0)), 1.0);
}
)";

}  // namespace contessa::gl::detail
