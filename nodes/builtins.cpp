// The built-in node types, one file each beside this one.
#include "graph/registry.h"

namespace kage {

void registerAlphaSimplify(Registry&);
void registerBlur(Registry&);
void registerCDL(Registry&);
void registerChecker(Registry&);
void registerClamp(Registry&);
void registerColorSpace(Registry&);
void registerComposite(Registry&);
void registerConstant(Registry&);
void registerCrop(Registry&);
void registerDepthComposite(Registry&);
void registerBoundaryLine(Registry&);
void registerDilate(Registry&);
void registerEdgeBlur(Registry&);
void registerLocalBlur(Registry&);
void registerLattice(Registry&);
void registerFrameHold(Registry&);
void registerFrameRange(Registry&);
void registerRamp(Registry&);
void registerRead(Registry&);
void registerRetime(Registry&);
void registerGrade(Registry&);
void registerInvert(Registry&);
void registerPremultiply(Registry&);
void registerSaturation(Registry&);
void registerMerge(Registry&);
void registerMultiplane(Registry&);
void registerReformat(Registry&);
void registerShadowMapProject(Registry&);
void registerShape(Registry&);
void registerShuffle(Registry&);
void registerSwitch(Registry&);
void registerTimeOffset(Registry&);
void registerTint(Registry&);
void registerTransform(Registry&);
void registerUnpremultiply(Registry&);
void registerWrite(Registry&);

void registerBuiltinNodes(Registry& r)
{
    registerAlphaSimplify(r);
    registerBlur(r);
    registerCDL(r);
    registerChecker(r);
    registerClamp(r);
    registerColorSpace(r);
    registerComposite(r);
    registerConstant(r);
    registerCrop(r);
    registerDepthComposite(r);
    registerBoundaryLine(r);
    registerDilate(r);
    registerEdgeBlur(r);
    registerLocalBlur(r);
    registerLattice(r);
    registerFrameHold(r);
    registerFrameRange(r);
    registerRamp(r);
    registerRead(r);
    registerRetime(r);
    registerGrade(r);
    registerInvert(r);
    registerPremultiply(r);
    registerSaturation(r);
    registerMerge(r);
    registerMultiplane(r);
    registerReformat(r);
    registerShadowMapProject(r);
    registerShape(r);
    registerShuffle(r);
    registerSwitch(r);
    registerTimeOffset(r);
    registerTint(r);
    registerTransform(r);
    registerUnpremultiply(r);
    registerWrite(r);
}

Registry& Registry::global()
{
    static Registry* r = [] {
        auto* reg = new Registry;  // never destroyed: node types outlive every static graph
        registerBuiltinNodes(*reg);
        return reg;
    }();
    return *r;
}

} // namespace kage
