// Types of the `mkt-gmm/mkt_gmm_bg.wasm` subpath: bundlers (Vite `?url`, esbuild's `file`
// loader) turn it into the URL of the .wasm file, to pass to `init({ module_or_path: url })`.
declare const wasmUrl: string;
export default wasmUrl;
