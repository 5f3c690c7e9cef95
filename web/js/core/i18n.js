// Messages come from the server's catalog (server/messages.toml), embedded in the page.
export function createTranslator(messages) {
  return function t(key, values = {}) {
    const text = messages[key];
    if (text === undefined) {
      // The page carries only the messages its scripts name (server/site/script_messages.py):
      // a key built in a way that reading the scripts cannot find is a bug, said out loud.
      console.error(`message «${key}» is not in this page's messages`);
      return key;
    }
    return text.replace(/\{(\w+)\}/g, (whole, name) => (name in values ? String(values[name]) : whole));
  };
}
