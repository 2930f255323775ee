// A module Web Worker that runs fits off the page's main thread, with its own instance of the
// WASM package. `K = auto` runs EM for every K in 2..15 and compares their BIC, which takes
// seconds; in here the page stays live (the current letter can still be dragged) meanwhile.
//
// Protocol (engine.js is the only sender):
//   in:  {id, pkgUrl, demosJson, options}   demosJson: DemoSet.toJson() (the importer's own
//                                            format, with explicit t); options: fit()'s options
//   out: {id, modelJson}                     Model.toJson(), the fit report included
//      | {id, error}                         the core's message
// The worker only moves data: the fit is the package's `fit`, exactly as on the main thread.

let pkg = null;

self.onmessage = async ({ data: { id, pkgUrl, demosJson, options } }) => {
  let set = null;
  let model = null;
  try {
    if (!pkg) {
      const module = await import(pkgUrl);
      await module.default();
      pkg = module;
    }
    set = pkg.importDemos("demos.json", new TextEncoder().encode(demosJson));
    model = pkg.fit(set, options);
    self.postMessage({ id, modelJson: model.toJson() });
  } catch (e) {
    self.postMessage({ id, error: e instanceof Error ? e.message : String(e) });
  } finally {
    model?.free();
    set?.free();
  }
};
