/* A GLES 2 program that links nothing but libdl: it opens libEGL.so.1 and libGLESv2.so.2 by
 * name with dlopen, takes the EGL functions from libEGL's handle, resolves every GL function
 * with eglGetProcAddress, draws a red triangle into a 64x64 pbuffer (Mesa's surfaceless platform, no window system), reads the centre pixel
 * back and swaps three times. It counts its own GL calls and prints them ("gl-calls N") so
 * that portloss exec's count can be checked against it. Exit 0 when the centre is red. */
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <EGL/egl.h>
#include <GLES2/gl2.h>

/* Mesa's surfaceless platform: pbuffers without a window system (EGL_MESA_platform_surfaceless). */
#define PLATFORM_SURFACELESS_MESA 0x31DD

static unsigned long gl_calls;
/* Every GL call goes through GL(name), which counts it. */
#define GL(f) (gl_calls++, p_##f)

#define EGL_FN(ret, name, args) static ret (*e_##name) args;
EGL_FN(EGLDisplay, eglGetPlatformDisplay, (EGLenum, void *, const EGLAttrib *))
EGL_FN(EGLBoolean, eglInitialize, (EGLDisplay, EGLint *, EGLint *))
EGL_FN(EGLBoolean, eglBindAPI, (EGLenum))
EGL_FN(EGLBoolean, eglChooseConfig, (EGLDisplay, const EGLint *, EGLConfig *, EGLint, EGLint *))
EGL_FN(EGLSurface, eglCreatePbufferSurface, (EGLDisplay, EGLConfig, const EGLint *))
EGL_FN(EGLContext, eglCreateContext, (EGLDisplay, EGLConfig, EGLContext, const EGLint *))
EGL_FN(EGLBoolean, eglMakeCurrent, (EGLDisplay, EGLSurface, EGLSurface, EGLContext))
EGL_FN(EGLBoolean, eglSwapBuffers, (EGLDisplay, EGLSurface))
EGL_FN(EGLBoolean, eglTerminate, (EGLDisplay))
EGL_FN(__eglMustCastToProperFunctionPointerType, eglGetProcAddress, (const char *))

static GLuint (*p_glCreateShader)(GLenum);
static void (*p_glShaderSource)(GLuint, GLsizei, const GLchar *const *, const GLint *);
static void (*p_glCompileShader)(GLuint);
static void (*p_glGetShaderiv)(GLuint, GLenum, GLint *);
static GLuint (*p_glCreateProgram)(void);
static void (*p_glAttachShader)(GLuint, GLuint);
static void (*p_glBindAttribLocation)(GLuint, GLuint, const GLchar *);
static void (*p_glLinkProgram)(GLuint);
static void (*p_glGetProgramiv)(GLuint, GLenum, GLint *);
static void (*p_glUseProgram)(GLuint);
static void (*p_glGenBuffers)(GLsizei, GLuint *);
static void (*p_glBindBuffer)(GLenum, GLuint);
static void (*p_glBufferData)(GLenum, GLsizeiptr, const void *, GLenum);
static void (*p_glVertexAttribPointer)(GLuint, GLint, GLenum, GLboolean, GLsizei, const void *);
static void (*p_glEnableVertexAttribArray)(GLuint);
static void (*p_glViewport)(GLint, GLint, GLsizei, GLsizei);
static void (*p_glClearColor)(GLfloat, GLfloat, GLfloat, GLfloat);
static void (*p_glClear)(GLbitfield);
static void (*p_glDrawArrays)(GLenum, GLint, GLsizei);
static void (*p_glReadPixels)(GLint, GLint, GLsizei, GLsizei, GLenum, GLenum, void *);
static GLenum (*p_glGetError)(void);

static void *must(void *p, const char *name) {
    if (!p) {
        fprintf(stderr, "dlopen_triangle: cannot resolve %s\n", name);
        exit(2);
    }
    return p;
}

#define FROM_EGL(name) e_##name = must(dlsym(egl, #name), #name)
#define FROM_PROC(name) p_##name = must((void *)e_eglGetProcAddress(#name), #name)

static GLuint shader(GLenum type, const char *src) {
    GLuint s = GL(glCreateShader)(type);
    GL(glShaderSource)(s, 1, &src, NULL);
    GL(glCompileShader)(s);
    GLint ok = 0;
    GL(glGetShaderiv)(s, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        fprintf(stderr, "dlopen_triangle: shader did not compile\n");
        exit(3);
    }
    return s;
}

int main(void) {
    void *egl = must(dlopen("libEGL.so.1", RTLD_NOW), "libEGL.so.1");
    void *gles = must(dlopen("libGLESv2.so.2", RTLD_NOW), "libGLESv2.so.2");
    (void)gles;
    FROM_EGL(eglGetPlatformDisplay);
    FROM_EGL(eglInitialize);
    FROM_EGL(eglBindAPI);
    FROM_EGL(eglChooseConfig);
    FROM_EGL(eglCreatePbufferSurface);
    FROM_EGL(eglCreateContext);
    FROM_EGL(eglMakeCurrent);
    FROM_EGL(eglSwapBuffers);
    FROM_EGL(eglTerminate);
    FROM_EGL(eglGetProcAddress);
    FROM_PROC(glCreateShader);
    FROM_PROC(glShaderSource);
    FROM_PROC(glCompileShader);
    FROM_PROC(glGetShaderiv);
    FROM_PROC(glCreateProgram);
    FROM_PROC(glAttachShader);
    FROM_PROC(glBindAttribLocation);
    FROM_PROC(glLinkProgram);
    FROM_PROC(glGetProgramiv);
    FROM_PROC(glUseProgram);
    FROM_PROC(glGenBuffers);
    FROM_PROC(glBindBuffer);
    FROM_PROC(glBufferData);
    FROM_PROC(glVertexAttribPointer);
    FROM_PROC(glEnableVertexAttribArray);
    FROM_PROC(glViewport);
    FROM_PROC(glClearColor);
    FROM_PROC(glClear);
    FROM_PROC(glDrawArrays);
    FROM_PROC(glReadPixels);
    FROM_PROC(glGetError);

    EGLDisplay dpy = e_eglGetPlatformDisplay(PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, NULL);
    if (dpy == EGL_NO_DISPLAY || !e_eglInitialize(dpy, NULL, NULL)) {
        fprintf(stderr, "dlopen_triangle: no EGL display\n");
        return 4;
    }
    e_eglBindAPI(EGL_OPENGL_ES_API);
    const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                     EGL_OPENGL_ES2_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                     EGL_BLUE_SIZE, 8, EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!e_eglChooseConfig(dpy, config_attribs, &config, 1, &n) || n < 1) {
        fprintf(stderr, "dlopen_triangle: no pbuffer config\n");
        return 4;
    }
    const EGLint pbuffer_attribs[] = {EGL_WIDTH, 64, EGL_HEIGHT, 64, EGL_NONE};
    EGLSurface surface = e_eglCreatePbufferSurface(dpy, config, pbuffer_attribs);
    const EGLint context_attribs[] = {EGL_CONTEXT_CLIENT_VERSION, 2, EGL_NONE};
    EGLContext ctx = e_eglCreateContext(dpy, config, EGL_NO_CONTEXT, context_attribs);
    if (surface == EGL_NO_SURFACE || ctx == EGL_NO_CONTEXT ||
        !e_eglMakeCurrent(dpy, surface, surface, ctx)) {
        fprintf(stderr, "dlopen_triangle: no context\n");
        return 4;
    }

    GLuint program = GL(glCreateProgram)();
    GL(glAttachShader)(program, shader(GL_VERTEX_SHADER,
        "attribute vec2 position;\n"
        "void main() { gl_Position = vec4(position, 0.0, 1.0); }\n"));
    GL(glAttachShader)(program, shader(GL_FRAGMENT_SHADER,
        "precision mediump float;\n"
        "void main() { gl_FragColor = vec4(1.0, 0.0, 0.0, 1.0); }\n"));
    GL(glBindAttribLocation)(program, 0, "position");
    GL(glLinkProgram)(program);
    GLint linked = 0;
    GL(glGetProgramiv)(program, GL_LINK_STATUS, &linked);
    if (!linked) {
        fprintf(stderr, "dlopen_triangle: program did not link\n");
        return 3;
    }
    static const GLfloat triangle[] = {-1.0f, -1.0f, 3.0f, -1.0f, -1.0f, 3.0f};
    GLuint vbo;
    GL(glGenBuffers)(1, &vbo);
    GL(glBindBuffer)(GL_ARRAY_BUFFER, vbo);
    GL(glBufferData)(GL_ARRAY_BUFFER, sizeof triangle, triangle, GL_STATIC_DRAW);
    GL(glVertexAttribPointer)(0, 2, GL_FLOAT, GL_FALSE, 0, (const void *)0);
    GL(glEnableVertexAttribArray)(0);
    unsigned char pixel[4] = {0, 0, 0, 0};
    for (int frame = 0; frame < 3; frame++) {
        GL(glViewport)(0, 0, 64, 64);
        GL(glClearColor)(0.0f, 0.0f, 1.0f, 1.0f);
        GL(glClear)(GL_COLOR_BUFFER_BIT);
        GL(glUseProgram)(program);
        GL(glDrawArrays)(GL_TRIANGLES, 0, 3);
        GL(glReadPixels)(32, 32, 1, 1, GL_RGBA, GL_UNSIGNED_BYTE, pixel);
        e_eglSwapBuffers(dpy, surface);
    }
    GLenum error = GL(glGetError)();
    printf("pixel %u %u %u %u\n", pixel[0], pixel[1], pixel[2], pixel[3]);
    printf("gl-error 0x%04X\n", error);
    printf("gl-calls %lu\n", gl_calls);
    e_eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    e_eglTerminate(dpy);
    return (pixel[0] > 200 && pixel[2] < 50 && error == GL_NO_ERROR) ? 0 : 1;
}
