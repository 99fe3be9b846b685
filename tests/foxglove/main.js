// main.js — mounts Foxglove Studio 1.48.0 (the UMD bundle of @foxglove/studio-base, whose exports
// land on window) the way its studio-web package does, with app settings and layouts kept in
// localStorage. window.seedLayout = {id, name, data}, set before the page loads, is stored as a
// local layout, so `?layoutId=ID` opens with it.
"use strict";
(function () {
  const studio = window;
  const h = React.createElement;

  class AppConfiguration {
    constructor(defaults) { this.defaults = defaults; this.listeners = new Map(); }
    key(name) { return "studio.app-configuration." + name; }
    get(name) {
      const v = localStorage.getItem(this.key(name));
      return v == null ? this.defaults[name] : JSON.parse(v);
    }
    async set(name, value) {
      if (value === undefined) localStorage.removeItem(this.key(name));
      else localStorage.setItem(this.key(name), JSON.stringify(value));
      for (const listener of this.listeners.get(name) || []) listener(value);
    }
    addChangeListener(name, listener) {
      if (!this.listeners.has(name)) this.listeners.set(name, new Set());
      this.listeners.get(name).add(listener);
    }
    removeChangeListener(name, listener) { this.listeners.get(name)?.delete(listener); }
  }

  class LayoutStorage {
    key(ns) { return "utilitor.layouts." + ns; }
    all(ns) { return JSON.parse(localStorage.getItem(this.key(ns)) || "{}"); }
    save(ns, all) { localStorage.setItem(this.key(ns), JSON.stringify(all)); }
    async list(ns) { return Object.values(this.all(ns)); }
    async get(ns, id) { return this.all(ns)[id]; }
    async put(ns, layout) { const all = this.all(ns); all[layout.id] = layout; this.save(ns, all); return layout; }
    async delete(ns, id) { const all = this.all(ns); delete all[id]; this.save(ns, all); }
    async importLayouts({ fromNamespace, toNamespace }) {
      this.save(toNamespace, Object.assign(this.all(toNamespace), this.all(fromNamespace)));
      this.save(fromNamespace, {});
    }
  }

  async function main() {
    const layouts = new LayoutStorage();
    const seed = window.seedLayout;
    if (seed) {
      await layouts.put("local", {
        id: seed.id, name: seed.name, permission: "CREATOR_WRITE",
        baseline: { data: seed.data, savedAt: new Date().toISOString() },
        working: undefined, syncInfo: undefined,
      });
    }
    await studio.waitForFonts();
    await studio.initI18n();
    ReactDOM.render(
      h(studio.App, {
        enableLaunchPreferenceScreen: false,
        deepLinks: [window.location.href],
        dataSources: [new studio.McapLocalDataSourceFactory(), new studio.RemoteDataSourceFactory()],
        appConfiguration: new AppConfiguration({ [studio.AppSetting.LAUNCH_PREFERENCE]: "web" }),
        layoutStorage: layouts,
        extensionLoaders: [new studio.IdbExtensionLoader("local")],
        enableGlobalCss: true,
      }),
      document.getElementById("root"),
    );
  }
  main().catch((e) => { console.error("Foxglove Studio did not start:", e); });
})();
